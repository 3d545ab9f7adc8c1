"""Grasping as an attachment: a fixed PyBullet constraint between the hand and an object.

A grasp in this harness is not simulated contact: once the hand is at the handle or the glass,
the object is rigidly attached at its current pose relative to the hand.
"""

from __future__ import annotations

from robot._bullet import pb


def attach_fixed(
    client: int, parent: int, parent_link: int, body: int, link: int, max_force: float
) -> int:
    """Rigidly attach ``body``'s ``link`` to ``parent``'s ``parent_link`` at their relative pose.

    Args:
        client: PyBullet client id.
        parent: Body id holding the object (the arm).
        parent_link: Link of ``parent`` the object is attached to.
        body: Body id of the object.
        link: Link of the object (-1: its base).
        max_force: Largest force the constraint applies [N].

    Returns:
        The PyBullet constraint id.
    """
    cid = client
    hand = pb.getLinkState(parent, parent_link, computeForwardKinematics=True, physicsClientId=cid)
    if link == -1:
        obj_pos, obj_orn = pb.getBasePositionAndOrientation(body, physicsClientId=cid)
    else:
        state = pb.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=cid)
        obj_pos, obj_orn = state[0], state[1]
    inv_pos, inv_orn = pb.invertTransform(hand[0], hand[1])
    rel_pos, rel_orn = pb.multiplyTransforms(inv_pos, inv_orn, obj_pos, obj_orn)
    constraint = int(
        pb.createConstraint(
            parent,
            parent_link,
            body,
            link,
            pb.JOINT_FIXED,
            [0, 0, 0],
            parentFramePosition=rel_pos,
            childFramePosition=[0, 0, 0],
            parentFrameOrientation=rel_orn,
            childFrameOrientation=[0, 0, 0, 1],
            physicsClientId=cid,
        )
    )
    pb.changeConstraint(constraint, maxForce=max_force, physicsClientId=cid)
    return constraint

"""Input devices: gamepad and keyboard mappings, replay, and a GUI smoke test on Xvfb."""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from support.xvfb import start_xvfb, stop_xvfb

from robot import gui
from robot.command import SafeCommand
from robot.gui import connect
from robot.scene import Scene
from study.trial.devices import (
    ESCAPE,
    DeviceError,
    JoystickConfig,
    JoystickDevice,
    KeyboardConfig,
    KeyboardDevice,
    ReplayDevice,
    keys_to_command,
    map_axes,
)
from study.trial.teleop import InputDevice, JoystickCommand

# ----------------------------------------------------------------------------- map_axes
PLAIN = JoystickConfig(
    axes=(0, 1, 2), invert=(False, False, False), deadband=0.0, gripper_button=0, stop_button=1
)
NO_BUTTONS = [0, 0]

# Raw readings as pygame reports them for a 6-axis Xbox-layout pad under Linux:
# (LX, LY, LT, RX, RY, RT); the triggers rest at -1, a stick at full deflection
# reads -1.0 one way and 32767/32768 the other.
REST = [0.0, 0.0, -1.0, 0.0, 0.0, -1.0]
FULL = 32767 / 32768


@pytest.mark.parametrize(
    ("axes", "buttons", "config", "expected"),
    [
        pytest.param([0.5, -0.25, 0.75], NO_BUTTONS, PLAIN, [0.5, -0.25, 0.75], id="identity"),
        pytest.param(
            [0.5, -0.25, 0.75],
            NO_BUTTONS,
            replace(PLAIN, invert=(True, False, True)),
            [-0.5, -0.25, -0.75],
            id="inversion",
        ),
        pytest.param(
            [0.1, 0.2, 0.3],
            NO_BUTTONS,
            replace(PLAIN, axes=(2, 0, 1)),
            [0.3, 0.1, 0.2],
            id="reordering",
        ),
        pytest.param(
            [0.0, -1.0, -1.0, 0.0, 0.0, -1.0],
            [0] * 11,
            JoystickConfig(),
            [1.0, 0.0, 0.0],
            id="default: left stick forward is +x",
        ),
        pytest.param(
            [-1.0, 0.0, -1.0, 0.0, 0.0, -1.0],
            [0] * 11,
            JoystickConfig(),
            [0.0, 1.0, 0.0],
            id="default: left stick left is +y",
        ),
        pytest.param(
            [0.0, 0.0, -1.0, 0.0, FULL, -1.0],
            [0] * 11,
            JoystickConfig(),
            [0.0, 0.0, -(FULL - 0.1) / 0.9],
            id="default: right stick back is -z",
        ),
        pytest.param(
            [0.05, -0.06, 0.04], NO_BUTTONS, replace(PLAIN, deadband=0.1), [0, 0, 0], id="in db"
        ),
        pytest.param(
            [0.06, 0.08, 0.0], NO_BUTTONS, replace(PLAIN, deadband=0.1), [0, 0, 0], id="at db"
        ),
        pytest.param(
            [0.1 + 1e-9, 0.0, 0.0],
            NO_BUTTONS,
            replace(PLAIN, deadband=0.1),
            [1e-9 / 0.9, 0.0, 0.0],
            id="just above db",
        ),
        pytest.param(
            [0.0, -0.55, 0.0], NO_BUTTONS, replace(PLAIN, deadband=0.1), [0, -0.5, 0], id="rescale"
        ),
        pytest.param([1.7, -3.0, 0.2], NO_BUTTONS, PLAIN, [1.0, -1.0, 0.2], id="raw overshoot"),
        pytest.param(
            [1.0, 1.0, 0.0], NO_BUTTONS, replace(PLAIN, deadband=0.1), [1, 1, 0], id="diagonal"
        ),
    ],
)
def test_map_axes_turns_recorded_raw_axes_into_the_expected_translation(
    axes: list[float], buttons: list[int], config: JoystickConfig, expected: list[float]
) -> None:
    cmd = map_axes(axes, buttons, config)
    np.testing.assert_allclose(cmd.translation, expected, rtol=1e-6, atol=1e-15)
    assert not cmd.button and not cmd.stop


def test_map_axes_gives_exact_zero_inside_the_deadband() -> None:
    cmd = map_axes([0.07, -0.07, 0.0], NO_BUTTONS, replace(PLAIN, deadband=0.1))
    assert np.array_equal(cmd.translation, np.zeros(3)) and not cmd.active


@pytest.mark.parametrize(
    ("buttons", "config", "button", "stop"),
    [
        ([1, 0], PLAIN, True, False),
        ([0, 1], PLAIN, False, True),
        ([True, True], PLAIN, True, True),
        ([0, 1], replace(PLAIN, stop_button=None), False, False),
        ([0, 0, 0, 1], replace(PLAIN, gripper_button=3, stop_button=None), True, False),
    ],
)
def test_map_axes_maps_gripper_and_stop_buttons(
    buttons: list[int], config: JoystickConfig, button: bool, stop: bool
) -> None:
    cmd = map_axes([0.0, 0.0, 0.0], buttons, config)
    assert (cmd.button, cmd.stop) == (button, stop)


@given(
    raw=st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3),
    deadband=st.floats(0.0, 0.9),
)
def test_map_axes_keeps_direction_and_is_zero_exactly_inside_the_deadband(
    raw: list[float], deadband: float
) -> None:
    u = map_axes(raw, NO_BUTTONS, replace(PLAIN, deadband=deadband)).translation
    r = np.array(raw)
    assert np.all(np.abs(u) <= 1.0)
    if np.linalg.norm(r) <= deadband:
        assert np.array_equal(u, np.zeros(3))
    elif np.all(np.abs(u) < 1.0):  # unclipped: same direction as the raw deflection
        np.testing.assert_allclose(np.cross(u, r), 0.0, atol=1e-12)
        assert np.all(np.sign(u) * np.sign(r) >= 0.0)  # no flipped component


def test_map_axes_rejects_an_axis_the_device_lacks() -> None:
    with pytest.raises(DeviceError, match=r"axis 4 \(table z\).*has 3 axes"):
        map_axes([0.0, 0.0, 0.0], NO_BUTTONS, replace(PLAIN, axes=(0, 1, 4)))


def test_map_axes_rejects_a_button_the_device_lacks() -> None:
    with pytest.raises(DeviceError, match=r"button 5 \(gripper\).*has 2 buttons"):
        map_axes([0.0, 0.0, 0.0], NO_BUTTONS, replace(PLAIN, gripper_button=5))


def test_map_axes_rejects_non_finite_axes() -> None:
    with pytest.raises(DeviceError, match="non-finite"):
        map_axes([0.0, float("nan"), 0.0], NO_BUTTONS, PLAIN)


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"deadband": 1.0}, r"deadband must be in \[0, 1\)"),
        ({"deadband": -0.1}, "deadband"),
        ({"axes": (0, 0, 1)}, "one axis drives two"),
        ({"axes": (0, 1)}, "need 3 entries"),
        ({"axes": (0, -1, 2)}, "axis for y"),
        ({"gripper_button": 1, "stop_button": 1}, "both the gripper and the stop"),
        ({"device_index": -1}, "device_index"),
    ],
)
def test_joystick_config_rejects_impossible_mappings(changes: dict, match: str) -> None:
    with pytest.raises(DeviceError, match=match):
        replace(PLAIN, **changes)


# ----------------------------------------------------------------------------- keyboard
DOWN = gui.KEY_IS_DOWN | gui.KEY_WAS_TRIGGERED  # first poll after a press
HELD = gui.KEY_IS_DOWN
RELEASED = gui.KEY_WAS_RELEASED
TAPPED = gui.KEY_WAS_TRIGGERED | gui.KEY_WAS_RELEASED  # pressed and released between two polls
KEYS = KeyboardConfig()


@pytest.mark.parametrize("state", [DOWN, HELD], ids=["pressed", "held"])
@pytest.mark.parametrize(
    ("key", "expected"),
    [
        (gui.KEY_UP_ARROW, [1, 0, 0]),
        (gui.KEY_DOWN_ARROW, [-1, 0, 0]),
        (gui.KEY_LEFT_ARROW, [0, 1, 0]),
        (gui.KEY_RIGHT_ARROW, [0, -1, 0]),
        (gui.KEY_PAGE_UP, [0, 0, 1]),
        (ord("e"), [0, 0, 1]),
        (gui.KEY_PAGE_DOWN, [0, 0, -1]),
        (ord("q"), [0, 0, -1]),
    ],
)
def test_each_motion_key_gives_its_signed_axis(key: int, expected: list[int], state: int) -> None:
    cmd = keys_to_command({key: state}, KEYS)
    assert np.array_equal(cmd.translation, expected)
    assert not cmd.button and not cmd.stop


@pytest.mark.parametrize(
    "pair",
    [
        (gui.KEY_UP_ARROW, gui.KEY_DOWN_ARROW),
        (gui.KEY_LEFT_ARROW, gui.KEY_RIGHT_ARROW),
        (ord("e"), ord("q")),
        (gui.KEY_PAGE_UP, ord("q")),
    ],
)
def test_opposite_keys_cancel(pair: tuple[int, int]) -> None:
    cmd = keys_to_command({pair[0]: HELD, pair[1]: DOWN}, KEYS)
    assert np.array_equal(cmd.translation, np.zeros(3))


def test_keys_on_different_axes_combine() -> None:
    cmd = keys_to_command({gui.KEY_UP_ARROW: HELD, gui.KEY_LEFT_ARROW: HELD, ord("q"): HELD}, KEYS)
    assert np.array_equal(cmd.translation, [1, 1, -1])


@pytest.mark.parametrize("key", [ESCAPE, gui.KEY_RETURN])
@pytest.mark.parametrize("state", [DOWN, HELD, TAPPED, RELEASED])
def test_a_stop_key_sets_stop(key: int, state: int) -> None:
    cmd = keys_to_command({key: state}, KEYS)
    assert cmd.stop and not cmd.active


@pytest.mark.parametrize("state", [RELEASED, TAPPED])
def test_a_motion_key_that_is_not_held_gives_no_motion(state: int) -> None:
    cmd = keys_to_command({gui.KEY_UP_ARROW: state}, KEYS)
    assert np.array_equal(cmd.translation, np.zeros(3)) and not cmd.stop


@pytest.mark.parametrize(
    ("state", "pressed"), [(DOWN, True), (HELD, True), (RELEASED, True), (0, False)]
)
def test_space_is_the_gripper_button(state: int, pressed: bool) -> None:
    """A release since the last poll counts: PyBullet reports a quick tap as released only."""
    cmd = keys_to_command({gui.KEY_SPACE: state}, KEYS)
    assert cmd.button == pressed and not cmd.active


def test_unmapped_keys_are_ignored() -> None:
    cmd = keys_to_command({-1: HELD, ord("w"): DOWN, gui.KEY_F1: HELD}, KEYS)
    assert not cmd.active and not cmd.button and not cmd.stop


def test_keyboard_speed_scales_a_held_key() -> None:
    cmd = keys_to_command({gui.KEY_RIGHT_ARROW: HELD}, replace(KEYS, speed=0.4))
    assert np.array_equal(cmd.translation, [0.0, -0.4, 0.0])


def test_keyboard_keys_are_configurable() -> None:
    wasd = replace(KEYS, x_plus=(ord("w"),), x_minus=(ord("s"),), z_plus=(ord("r"),))
    assert np.array_equal(keys_to_command({ord("w"): HELD}, wasd).translation, [1, 0, 0])
    assert not keys_to_command({gui.KEY_UP_ARROW: HELD}, wasd).active


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"x_plus": (gui.KEY_DOWN_ARROW,)}, "in both x_plus and x_minus"),
        ({"gripper": (ESCAPE,)}, "in both gripper and stop"),
        ({"z_plus": (-1,)}, "unmapped"),
        ({"speed": 0.0}, "speed"),
        ({"speed": 1.5}, "speed"),
    ],
)
def test_keyboard_config_rejects_ambiguous_keys(changes: dict, match: str) -> None:
    with pytest.raises(DeviceError, match=match):
        replace(KEYS, **changes)


def test_keyboard_device_refuses_a_direct_client() -> None:
    client = connect(gui=False)
    try:
        with pytest.raises(DeviceError, match="needs a PyBullet GUI client"):
            KeyboardDevice(client)
    finally:
        gui.disconnect(client)
    with pytest.raises(DeviceError, match="not connected"):
        KeyboardDevice(client)


# ----------------------------------------------------------------------------- joystick
@pytest.fixture()
def sdl_headless(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    monkeypatch.setenv("SDL_JOYSTICK_HIDAPI", "0")


def test_joystick_device_without_a_joystick_says_so(sdl_headless: None) -> None:
    pygame = pytest.importorskip("pygame")
    pygame.joystick.init()
    connected = pygame.joystick.get_count()
    pygame.joystick.quit()
    if connected:
        pytest.skip(f"a real joystick is connected ({connected} seen)")
    with pytest.raises(DeviceError, match=r"no joystick connected .*--input keyboard"):
        JoystickDevice()
    assert not pygame.joystick.get_init() and not pygame.display.get_init()


class FakeJoystick:
    """Stands in for pygame's JoystickType: a pad whose state the test sets."""

    def __init__(self, axes: list[float], buttons: list[int]) -> None:
        self.axes, self.buttons = axes, buttons

    def init(self) -> None:
        pass

    def get_instance_id(self) -> int:
        return 41

    def get_name(self) -> str:
        return "Fake Pad"

    def get_numaxes(self) -> int:
        return len(self.axes)

    def get_axis(self, i: int) -> float:
        return self.axes[i]

    def get_numbuttons(self) -> int:
        return len(self.buttons)

    def get_button(self, i: int) -> bool:
        return bool(self.buttons[i])


@pytest.fixture()
def fake_pad(sdl_headless: None, monkeypatch: pytest.MonkeyPatch) -> Iterator[FakeJoystick]:
    pygame = pytest.importorskip("pygame")
    pad = FakeJoystick(list(REST), [0] * 11)
    monkeypatch.setattr(pygame.joystick, "get_count", lambda: 1)
    monkeypatch.setattr(pygame.joystick, "Joystick", lambda index: pad)
    yield pad


def test_joystick_device_reads_the_pad_through_the_mapping(fake_pad: FakeJoystick) -> None:
    with JoystickDevice() as device:
        assert isinstance(device, InputDevice) and device.name == "Fake Pad"
        assert not device.read().active
        fake_pad.axes[1], fake_pad.axes[4] = -0.5, 0.8  # left stick forward, right stick back
        fake_pad.buttons[0] = 1
        cmd = device.read()
    v = np.array([0.5, 0.0, -0.8])
    norm = np.linalg.norm(v)
    np.testing.assert_allclose(cmd.translation, v * (norm - 0.1) / 0.9 / norm, rtol=1e-12)
    assert cmd.button and not cmd.stop


def test_joystick_device_reports_an_unplugged_pad(fake_pad: FakeJoystick) -> None:
    import pygame

    device = JoystickDevice()
    try:
        pygame.event.post(pygame.event.Event(pygame.JOYDEVICEREMOVED, instance_id=41))
        with pytest.raises(DeviceError, match="'Fake Pad' was disconnected"):
            device.read()
    finally:
        device.close()
    with pytest.raises(DeviceError, match="closed"):
        device.read()


def test_joystick_device_checks_the_mapping_against_the_pad(fake_pad: FakeJoystick) -> None:
    import pygame

    fake_pad.axes = [0.0, 0.0]  # a two-axis pad: the default z axis (4) is missing
    with pytest.raises(DeviceError, match=r"axis 4 \(table z\).*has 2 axes"):
        JoystickDevice()
    assert not pygame.joystick.get_init()


def test_joystick_device_rejects_a_device_index_out_of_range(fake_pad: FakeJoystick) -> None:
    with pytest.raises(DeviceError, match=r"device_index 2 is out of range.*sees 1"):
        JoystickDevice(JoystickConfig(device_index=2))


def test_importing_devices_needs_no_pygame_and_pygame_stays_quiet() -> None:
    code = (
        "import sys, study.trial.devices.joystick as d; loaded = 'pygame' in sys.modules; "
        "d._import_pygame(); print('loaded' if loaded else 'lazy')"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60
    )
    assert out.stdout.strip() == "lazy"
    assert "Hello from the pygame community" not in out.stdout + out.stderr


# ----------------------------------------------------------------------------- replay
def test_replay_returns_the_record_in_order_then_stops() -> None:
    rng = np.random.default_rng(7)
    u = rng.uniform(-1.0, 1.0, size=(25, 3))
    u[3] = [1.0, -1.0, 0.0]
    b = rng.random(25) < 0.3
    device = ReplayDevice(u, b)
    assert isinstance(device, InputDevice) and device.remaining == 25
    got = [device.read() for _ in range(25)]
    assert np.array_equal(np.stack([c.translation for c in got]), u)
    assert np.array_equal([c.button for c in got], b)
    assert not any(c.stop for c in got) and device.remaining == 0
    for _ in range(3):
        end = device.read()
        assert end.stop and not end.active and not end.button


def test_replay_is_not_changed_by_later_edits_of_the_arrays() -> None:
    u, b = np.full((2, 3), 0.5), np.array([1, 0])
    device = ReplayDevice.from_arrays(u, b)
    u[:] = 0.0
    b[:] = 0
    first = device.read()
    assert np.array_equal(first.translation, [0.5, 0.5, 0.5]) and first.button


def test_replay_without_buttons_and_an_empty_record() -> None:
    assert not ReplayDevice(np.zeros((1, 3))).read().button
    empty = ReplayDevice(np.zeros((0, 3)))
    assert empty.remaining == 0 and empty.read().stop


@pytest.mark.parametrize(
    ("translations", "buttons", "match"),
    [
        (np.zeros((4, 2)), None, r"shape \(N, 3\), got \(4, 2\)"),
        (np.zeros(3), None, r"shape \(N, 3\), got \(3,\)"),
        (np.zeros((4, 3)), np.zeros(3), r"buttons must have shape \(4,\)"),
        (np.zeros((4, 3)), np.zeros((4, 1)), r"buttons must have shape \(4,\)"),
        (np.full((2, 3), np.nan), None, "NaN or inf"),
        (np.full((2, 3), 1.5), None, r"in \[-1, 1\]"),
        (np.zeros((2, 3)), np.array([0, 2]), "bool or 0/1"),
        ([[0.0, 0.0], [0.0]], None, "not a numeric array"),
    ],
)
def test_replay_rejects_malformed_records(
    translations: object, buttons: object, match: str
) -> None:
    with pytest.raises(DeviceError, match=match):
        ReplayDevice(translations, buttons)  # type: ignore[arg-type]


# ----------------------------------------------------------------------------- GUI smoke
def _x_connectable(display: str) -> bool:
    """Whether an X client can open ``display``.

    Checked before PyBullet opens its window: PyBullet ends the whole process
    (exit code 0) when it cannot connect to the X server.
    """
    try:
        xlib = ctypes.CDLL(ctypes.util.find_library("X11") or "libX11.so.6")
    except OSError:
        return False
    xlib.XOpenDisplay.restype = ctypes.c_void_p
    xlib.XOpenDisplay.argtypes = [ctypes.c_char_p]
    xlib.XCloseDisplay.argtypes = [ctypes.c_void_p]
    handle = xlib.XOpenDisplay(display.encode())
    if not handle:
        return False
    xlib.XCloseDisplay(handle)
    return True


@pytest.fixture(scope="module")
def x_display() -> Iterator[tuple[str, bool]]:
    """An X display (name, whether this test started it); Xvfb in CI is mandatory."""
    binary = shutil.which("Xvfb")
    if binary is None:
        if os.environ.get("CI"):
            pytest.fail("Xvfb is missing in CI: .ci/run must install Debian's xvfb")
        display = os.environ.get("DISPLAY", "")
        if display and _x_connectable(display):
            yield display, False
            return
        pytest.skip("no X display and no Xvfb binary (apt-get install xvfb) for the GUI test")
    proc, display, pipe = start_xvfb(binary)
    try:
        if not _x_connectable(display):
            pytest.fail(f"Xvfb runs on {display} but an X client cannot connect to it")
        with pytest.MonkeyPatch.context() as mp:
            mp.setenv("DISPLAY", display)
            yield display, True
    finally:
        stop_xvfb(proc, pipe)


@pytest.fixture(scope="module")
def gui_scene(x_display: tuple[str, bool]) -> Iterator[Scene]:
    with Scene(gui=True) as scene:
        yield scene


def _poll(
    device: KeyboardDevice, scene: Scene, until: Callable[[JoystickCommand], bool]
) -> JoystickCommand:
    deadline = time.monotonic() + 5.0
    while True:
        cmd = device.read()
        if until(cmd) or time.monotonic() > deadline:
            return cmd
        scene.panda.apply(SafeCommand.unfiltered(scene.panda, np.zeros(7)))
        time.sleep(0.005)


def test_keyboard_device_in_the_gui_reads_idle_while_no_key_is_pressed(gui_scene: Scene) -> None:
    device = KeyboardDevice(gui_scene.client)
    for _ in range(50):
        cmd = device.read()
        assert isinstance(cmd, JoystickCommand) and cmd.translation.shape == (3,)
        assert not cmd.active and not cmd.button and not cmd.stop
        gui_scene.panda.apply(SafeCommand.unfiltered(gui_scene.panda, np.zeros(7)))
    device.close()
    with pytest.raises(DeviceError, match="closed"):
        device.read()


def test_a_held_up_arrow_in_the_gui_reads_as_plus_x(
    gui_scene: Scene, x_display: tuple[str, bool]
) -> None:
    display, own = x_display
    if not own:
        pytest.skip("keys are injected only into the test's own Xvfb, never a real desktop")
    xdotool = shutil.which("xdotool")
    if xdotool is None:
        if os.environ.get("CI"):
            pytest.fail("xdotool is missing in CI: .ci/run must install Debian's xdotool")
        pytest.skip("xdotool is not installed (apt-get install xdotool)")

    def run(*args: str) -> str:
        return subprocess.run(
            [xdotool, *args], check=True, capture_output=True, text=True, timeout=10
        ).stdout

    window = run("search", "--sync", "--name", "Bullet Physics").split()[0]
    run("windowfocus", "--sync", window)
    device = KeyboardDevice(gui_scene.client)
    run("keydown", "Up")
    try:
        held = _poll(device, gui_scene, lambda c: c.active)
    finally:
        run("keyup", "Up")
    released = _poll(device, gui_scene, lambda c: not c.active)
    assert np.array_equal(held.translation, [1.0, 0.0, 0.0]) and not held.stop
    assert not released.active


def test_a_paced_gui_trial_follows_the_keyboard_in_real_time(
    gui_scene: Scene, x_display: tuple[str, bool]
) -> None:
    import dataclasses

    from assist.base import NoAssist
    from robot.safety import SafetyFilter
    from study.trial.loop import run_trial
    from study.trial.tasks import get_task
    from study.trial.teleop import DeviceParticipant

    display, own = x_display
    xdotool = shutil.which("xdotool")
    device = KeyboardDevice(gui_scene.client)
    task = dataclasses.replace(get_task("tape"), timeout=1.0)
    if own and xdotool is not None:
        window = subprocess.run(
            [xdotool, "search", "--sync", "--name", "Bullet Physics"],
            check=True,
            capture_output=True,
            text=True,
            timeout=10,
        ).stdout.split()[0]
        subprocess.run([xdotool, "windowfocus", "--sync", window], check=True, timeout=10)
        # hold the up arrow for a while early in the trial (wall clock: the software-rendered
        # window under Xvfb is slower than real time, so the trial lags the clock)
        presser = subprocess.Popen(
            ["sh", "-c", f"sleep 0.3; {xdotool} keydown Up; sleep 1.5; {xdotool} keyup Up"]
        )
    else:
        presser = None
    start = time.monotonic()
    result = run_trial(
        gui_scene,
        task,
        DeviceParticipant(device),
        NoAssist(),
        SafetyFilter(),
        rng=np.random.default_rng(0),
        paced=True,
    )
    wall = time.monotonic() - start
    if presser is not None:
        presser.wait(timeout=10)
    assert result.outcome == "timeout"
    assert wall >= 0.95 * result.duration_s  # paced: never faster than the wall clock
    if presser is not None:
        pushed = result.steps["u_h"][:, 0] > 0
        assert pushed.sum() >= 3
        assert np.all(result.steps["u_h"][pushed] == [1.0, 0.0, 0.0])
        moved = result.steps["ee"][pushed][-1, 0] - result.steps["ee"][0, 0]
        assert moved > 0.005  # the hand went +x while the key was held

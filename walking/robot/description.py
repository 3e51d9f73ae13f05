"""A robot as data: a description folder (``robot.toml`` and its two CSV tables).

:func:`load_description` reads a folder into a frozen :class:`RobotDescription`:
the tables of :mod:`walking.robot.figures` and what ``robot.toml`` names and sets
(actuated joints in order, each leg's chain and soles, the F/T and IMU mounting,
the standing pose, joint gains, contact and fall limits). Every name is checked
against the tables and every number against its range; a problem raises
:class:`~walking.exceptions.ModelDefinitionError` naming the file and the key.
COMAN's folder is ``walking/robots/coman/`` (:data:`COMAN`); its ``robot.toml``
says where each value comes from. Numpy and the standard library only.

Per-side tuples are ordered (left, right), like the model plant's masses.
"""

import hashlib
import math
import tomllib
from dataclasses import dataclass
from functools import cache, cached_property
from pathlib import Path
from types import MappingProxyType
from typing import Any

from walking.exceptions import ModelDefinitionError, unknown_key_hint
from walking.robot.figures import JointRow, LinkRow, read_joint_table, read_link_table

#: The two feet, in the order every per-foot array uses.
FEET = ("left", "right")
#: The description file of a robot folder.
DESCRIPTION_FILE = "robot.toml"
#: The packaged robots, and the default one.
ROBOTS = Path(__file__).resolve().parents[1] / "robots"
COMAN = ROBOTS / "coman"
#: The leg chain's joints, in order (names of ``legs.<side>.joints``).
LEG_CHAIN = ("hip pitch", "hip roll", "hip yaw", "knee", "ankle roll", "ankle pitch")


@dataclass(frozen=True)
class Gains:
    """A joint servo's gains: ``kp`` [N m/rad], ``kv`` [N m s/rad]."""

    kp: float
    kv: float


@dataclass(frozen=True)
class LegDescription:
    """One leg's names (see ``robot.toml``'s ``[legs.<side>]``).

    Attributes:
        side: ``"left"`` or ``"right"``.
        joints: Hip pitch, hip roll, hip yaw, knee, ankle roll, ankle pitch.
        link: The hip pitch joint's child; its subtree is the leg.
        hip_link: The hip roll joint's child; its origin is the hip centre.
        ankle_link: The ankle roll joint's child; its origin is the ankle centre.
        foot: The ankle pitch joint's child.
        sole_frame: Frame on the sole's bottom face under the ankle.
        sole_corners: The four frames (relative to the sole frame) the sole box spans.
        ft_frame: The ankle force/torque frame.
        sole_plate: The massless body welded at the F/T frame (the model's own).
        sole_geom: The sole box (the model's own).
        force_sensor: The F/T sensor's force reading (the model's own).
        torque_sensor: The F/T sensor's torque reading (the model's own).
    """

    side: str
    joints: tuple[str, ...]
    link: str
    hip_link: str
    ankle_link: str
    foot: str
    sole_frame: str
    sole_corners: tuple[str, ...]
    ft_frame: str
    sole_plate: str
    sole_geom: str
    force_sensor: str
    torque_sensor: str


@dataclass(frozen=True)
class ArmDescription:
    """One arm: its actuated joints from the shoulder out."""

    side: str
    joints: tuple[str, ...]


@dataclass(frozen=True, eq=False)
class RobotDescription:
    """A robot: its tables and what ``robot.toml`` names and sets.

    Compared and hashed by identity (it is a cache key). ``scale`` and
    ``leg_mass_scale`` record what :func:`walking.robot.scaling.scaled` applied to
    the folder's figures (1 as written).

    Attributes:
        name: The robot's (and its MuJoCo model's) name.
        folder: The description folder.
        joints: ``joints.csv`` by joint name, in its order.
        links: ``links.csv`` by link name.
        root: The floating base link.
        torso: The upper-body link above the waist joints.
        actuated: The actuated joints in actuator (and joint-vector) order.
        waist_joints: The waist joints.
        legs: (left, right).
        arms: The arms, (left, right) or none.
        imu_body: The IMU's link (the body it is mounted on).
        stand_waist_height: Waist origin above the soles when standing [m].
        stand_joints: The standing pose's angles of named non-leg joints [rad].
        leg_gains: Servo gains of the leg joints.
        upper_gains: Servo gains of every other actuated joint.
        torque_limit: Actuator torque limit [N m].
        armature: Rotor inertia of every actuated joint [kg m^2].
        damping: Passive damping of every actuated joint [N m s/rad].
        friction: Sliding, torsional, rolling friction of soles and floor.
        condim: MuJoCo contact dimension of soles and floor.
        sole_solref: The soles' contact time constant [s] and damping ratio.
        sole_half_thickness: Half the sole box's thickness [m].
        contact_threshold: Normal force below which a foot is in the air [N].
        fall_height_fraction: Fall when the waist is below this fraction of
            its standing height above the lower sole.
        fall_tilt: Fall when the waist tilts more than this [rad].
        scale: Geometric scale applied to the folder's figures.
        leg_mass_scale: Factor applied to the legs' masses and inertias.
    """

    name: str
    folder: Path
    joints: MappingProxyType
    links: MappingProxyType
    root: str
    torso: str
    actuated: tuple[str, ...]
    waist_joints: tuple[str, ...]
    legs: tuple[LegDescription, LegDescription]
    arms: tuple[ArmDescription, ...]
    imu_body: str
    stand_waist_height: float
    stand_joints: MappingProxyType
    leg_gains: Gains
    upper_gains: Gains
    torque_limit: float
    armature: float
    damping: float
    friction: tuple[float, float, float]
    condim: int
    sole_solref: tuple[float, float]
    sole_half_thickness: float
    contact_threshold: float
    fall_height_fraction: float
    fall_tilt: float
    scale: float = 1.0
    leg_mass_scale: float = 1.0

    @cached_property
    def joint_index(self) -> dict[str, int]:
        """Index of each actuated joint in actuator (and joint-vector) order."""
        return {name: i for i, name in enumerate(self.actuated)}

    @cached_property
    def leg_joints(self) -> frozenset[str]:
        """The joints of both legs."""
        return frozenset(j for leg in self.legs for j in leg.joints)

    def joint_by_child(self, child: str) -> JointRow:
        """The joint whose child is ``child``."""
        row = self._by_child.get(child)
        if row is None:
            raise ModelDefinitionError(
                f"{self.folder / DESCRIPTION_FILE}: no joint of the joints table has "
                f"child {child!r}")
        return row

    @cached_property
    def _by_child(self) -> dict[str, JointRow]:
        return {row.child: row for row in self.joints.values()}

    def subtree(self, link: str) -> tuple[str, ...]:
        """``link`` and every link or frame below it in the joints table, depth first."""
        out, stack = [], [link]
        children: dict[str, list[str]] = {}
        for row in self.joints.values():
            children.setdefault(row.parent, []).append(row.child)
        while stack:
            node = stack.pop()
            out.append(node)
            stack.extend(reversed(children.get(node, [])))
        return tuple(out)

    @cached_property
    def leg_links(self) -> frozenset[str]:
        """The links and frames of both legs (each leg's ``link`` and below)."""
        return frozenset(n for leg in self.legs for n in self.subtree(leg.link))

    @cached_property
    def arm_links(self) -> frozenset[str]:
        """The links and frames of the arms (each arm's first joint's child and below)."""
        return frozenset(n for arm in self.arms
                         for n in self.subtree(self.joints[arm.joints[0]].child))


class _Table:
    """A TOML table read key by key, with errors naming the file and the dotted key."""

    def __init__(self, path: Path, data: dict, prefix: str = ""):
        self.path, self.data, self.prefix = path, data, prefix
        self._read: set[str] = set()

    def key(self, name: str) -> str:
        return f"{self.prefix}{name}"

    def fail(self, name: str, problem: str) -> ModelDefinitionError:
        return ModelDefinitionError(f"{self.path}: {self.key(name)}: {problem}")

    def raw(self, name: str, default: Any = ...) -> Any:
        self._read.add(name)
        if name not in self.data:
            if default is ...:
                raise self.fail(name, "missing")
            return default
        return self.data[name]

    def table(self, name: str, default: Any = ...) -> "_Table":
        value = self.raw(name, {} if default is not ... else ...)
        if not isinstance(value, dict):
            raise self.fail(name, f"must be a table, got {value!r}")
        return _Table(self.path, value, f"{self.key(name)}.")

    def text(self, name: str) -> str:
        value = self.raw(name)
        if not isinstance(value, str) or not value:
            raise self.fail(name, f"must be a non-empty string, got {value!r}")
        return value

    def names(self, name: str, count: int | None = None) -> tuple[str, ...]:
        value = self.raw(name)
        if not (isinstance(value, list) and all(isinstance(v, str) and v for v in value)):
            raise self.fail(name, f"must be a list of names, got {value!r}")
        if count is not None and len(value) != count:
            raise self.fail(name, f"must list {count} names, got {len(value)}")
        if len(set(value)) != len(value):
            raise self.fail(name, f"names a joint twice: {value!r}")
        return tuple(value)

    def number(self, name: str, *, positive: bool = False, nonnegative: bool = False,
               at_most: float | None = None) -> float:
        value = self.raw(name)
        if isinstance(value, bool) or not isinstance(value, int | float) \
                or not math.isfinite(value):
            raise self.fail(name, f"must be a finite number, got {value!r}")
        if positive and not value > 0:
            raise self.fail(name, f"must be positive, got {value!r}")
        if nonnegative and value < 0:
            raise self.fail(name, f"must not be negative, got {value!r}")
        if at_most is not None and value > at_most:
            raise self.fail(name, f"must be at most {at_most:g}, got {value!r}")
        return float(value)

    def numbers(self, name: str, count: int, *, nonnegative: bool = False
                ) -> tuple[float, ...]:
        value = self.raw(name)
        if not (isinstance(value, list) and len(value) == count and all(
                isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
                for v in value)):
            raise self.fail(name, f"must be a list of {count} finite numbers, got {value!r}")
        if nonnegative and min(value) < 0:
            raise self.fail(name, f"must not be negative, got {value!r}")
        return tuple(float(v) for v in value)

    def done(self) -> None:
        """Refuse keys nobody read (a typo would otherwise be silently ignored)."""
        extra = [k for k in self.data if k not in self._read]
        if extra:
            raise self.fail(extra[0], "unknown key" + unknown_key_hint(extra[0], self._read))


def _read_toml(path: Path) -> dict:
    try:
        with open(path, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise ModelDefinitionError(
            f"{path}: no such file (a robot description is a folder holding "
            f"{DESCRIPTION_FILE} and its tables, e.g. {COMAN})") from None
    except (OSError, UnicodeDecodeError) as error:
        raise ModelDefinitionError(f"{path}: cannot read it: {error}") from None
    except tomllib.TOMLDecodeError as error:
        raise ModelDefinitionError(f"{path}: not valid TOML: {error}") from None


def _leg(top: _Table, side: str, joints: dict[str, JointRow], links: dict[str, LinkRow],
         by_child: dict[str, JointRow], actuated: tuple[str, ...]) -> LegDescription:
    t = top.table("legs").table(side)
    chain = t.names("joints", len(LEG_CHAIN))
    for name in chain:
        if name not in actuated:
            raise t.fail("joints", f"{name!r} is not in actuated")
    leg = LegDescription(
        side=side, joints=chain, link=t.text("link"), hip_link=t.text("hip_link"),
        ankle_link=t.text("ankle_link"), foot=t.text("foot"), sole_frame=t.text("sole_frame"),
        sole_corners=t.names("sole_corners", 4), ft_frame=t.text("ft_frame"),
        sole_plate=t.text("sole_plate"), sole_geom=t.text("sole_geom"),
        force_sensor=t.text("force_sensor"), torque_sensor=t.text("torque_sensor"))
    for key, joint in (("link", 0), ("hip_link", 1), ("ankle_link", 4), ("foot", 5)):
        name = getattr(leg, key)
        if joints[chain[joint]].child != name:
            raise t.fail(key, f"{name!r} is not the child of the {LEG_CHAIN[joint]} joint "
                              f"{chain[joint]!r} (its child is {joints[chain[joint]].child!r})")
        if name not in links:
            raise t.fail(key, f"{name!r} has no row in the links table")
    for key in ("sole_frame", "ft_frame"):
        if getattr(leg, key) not in by_child:
            raise t.fail(key, f"{getattr(leg, key)!r} is no joint's child in the joints table")
    for corner in leg.sole_corners:
        if corner not in by_child:
            raise t.fail("sole_corners", f"{corner!r} is no joint's child in the joints table")
    t.done()
    return leg


def _parse(folder: Path) -> RobotDescription:
    path = folder / DESCRIPTION_FILE
    top = _Table(path, _read_toml(path))
    name = top.text("name")
    joints = read_joint_table(folder / top.text("joints_table"))
    links = read_link_table(folder / top.text("links_table"))
    by_child = {row.child: row for row in joints.values()}

    root, torso = top.text("root"), top.text("torso")
    for key, link in (("root", root), ("torso", torso)):
        if link not in links:
            raise top.fail(key, f"{link!r} has no row in the links table")
    actuated = top.names("actuated")
    for joint in actuated:
        if joint not in joints:
            raise top.fail("actuated", f"{joint!r} is not in the joints table")
        if joints[joint].type == "fixed":
            raise top.fail("actuated", f"{joint!r} is a fixed joint")
    waist = top.names("waist_joints")
    for joint in waist:
        if joint not in actuated:
            raise top.fail("waist_joints", f"{joint!r} is not in actuated")
    legs_table = top.table("legs")
    for side in legs_table.data:
        if side not in FEET:
            raise legs_table.fail(side, f"unknown leg; the legs are {', '.join(FEET)}")
    legs = tuple(_leg(top, side, joints, links, by_child, actuated) for side in FEET)
    arms_table = top.table("arms", {})
    arms = []
    for side in FEET:
        if side in arms_table.data:
            t = arms_table.table(side)
            arm = ArmDescription(side, t.names("joints"))
            for joint in arm.joints:
                if joint not in actuated:
                    raise t.fail("joints", f"{joint!r} is not in actuated")
            t.done()
            arms.append(arm)
    arms_table.done()
    leg_joints = {j for leg in legs for j in leg.joints}
    imu = top.table("imu")
    imu_body = imu.text("link")
    if imu_body not in links or imu_body not in by_child:
        raise imu.fail("link", f"{imu_body!r} must be a link with a row in the links table "
                               "and a joint in the joints table")
    imu.done()

    stand = top.table("stand")
    stand_joints = stand.table("joints", {})
    pose = {}
    for joint in stand_joints.data:
        if joint not in actuated or joint in leg_joints:
            raise stand_joints.fail(joint, "must be an actuated joint outside the legs (the "
                                           "legs' angles come from the leg IK)")
        pose[joint] = stand_joints.number(joint)
    stand_joints.done()
    waist_height = stand.number("waist_height_m", positive=True)
    stand.done()

    gains = top.table("gains")
    torque_limit = gains.number("torque_limit_nm", positive=True)
    # One rule for every servo: the torque limit at a saturation error, and a
    # derivative time (robot.toml's [gains] says why).
    errors = gains.table("saturation_error_rad")
    derivative = gains.number("derivative_time_s", nonnegative=True)
    servo = {}
    for group in ("leg", "upper"):
        kp = torque_limit / errors.number(group, positive=True)
        servo[group] = Gains(kp, kp * derivative)
    errors.done()
    armature = gains.number("armature", nonnegative=True)
    damping = gains.number("damping", nonnegative=True)
    gains.done()

    contact = top.table("contact")
    friction = contact.numbers("friction", 3, nonnegative=True)
    condim = contact.raw("condim")
    if condim not in (1, 3, 4, 6) or isinstance(condim, bool):
        raise contact.fail("condim", f"must be 1, 3, 4 or 6 (MuJoCo's contact dimensions), "
                                     f"got {condim!r}")
    solref = contact.numbers("sole_solref", 2, nonnegative=True)
    thickness = contact.number("sole_half_thickness_m", positive=True)
    contact.done()
    ft = top.table("ft")
    threshold = ft.number("contact_threshold_n", positive=True)
    ft.done()
    fall = top.table("fall")
    fraction = fall.number("waist_height_fraction", positive=True, at_most=1.0)
    tilt = math.radians(fall.number("tilt_deg", positive=True, at_most=180.0))
    fall.done()
    top.done()
    return RobotDescription(
        name=name, folder=folder, joints=MappingProxyType(joints),
        links=MappingProxyType(links), root=root, torso=torso, actuated=actuated,
        waist_joints=waist, legs=legs, arms=tuple(arms), imu_body=imu_body,
        stand_waist_height=waist_height, stand_joints=MappingProxyType(pose),
        leg_gains=servo["leg"], upper_gains=servo["upper"], torque_limit=torque_limit,
        armature=armature, damping=damping, friction=friction, condim=int(condim),
        sole_solref=solref, sole_half_thickness=thickness, contact_threshold=threshold,
        fall_height_fraction=fraction, fall_tilt=tilt)


def _files(folder: Path) -> list[Path]:
    """The files a description is read from: robot.toml and the tables it names."""
    path = folder / DESCRIPTION_FILE
    data = _read_toml(path)
    names = [data.get("joints_table"), data.get("links_table")]
    return [path, *(folder / n for n in names if isinstance(n, str))]


def _stamp(folder: Path) -> tuple:
    out = []
    for p in _files(folder):
        try:
            st = p.stat()
        except OSError:
            out.append((str(p), None))
        else:
            out.append((str(p), st.st_mtime_ns, st.st_size))
    return tuple(out)


@cache
def _load(folder: Path, stamp: tuple) -> RobotDescription:  # noqa: ARG001 (cache key)
    return _parse(folder)


def load_description(folder: Path | str | None = None) -> RobotDescription:
    """The description in ``folder`` (default: COMAN's), read once per version of its
    files.

    Raises:
        ModelDefinitionError: A missing folder or file, a missing or unknown key, a
            name the tables lack, a number out of range; the message names the file
            and the key.
    """
    folder = COMAN if folder is None else Path(folder)
    if not folder.is_dir():
        raise ModelDefinitionError(
            f"{folder}: not a folder (a robot description is a folder holding "
            f"{DESCRIPTION_FILE}, joints.csv and links.csv, e.g. {COMAN})")
    folder = folder.resolve()
    return _load(folder, _stamp(folder))


def description_digest(folder: Path | str | None = None) -> str:
    """SHA-256 of a description's files (robot.toml and its tables), hex."""
    folder = COMAN if folder is None else Path(folder)
    digest = hashlib.sha256()
    for path in _files(Path(folder)):
        digest.update(path.name.encode())
        try:
            digest.update(path.read_bytes())
        except OSError as error:
            raise ModelDefinitionError(f"{path}: cannot read it: {error}") from None
    return digest.hexdigest()

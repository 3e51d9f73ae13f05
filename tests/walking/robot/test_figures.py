"""The joint and link tables of a description (``walking.robot.figures``), on COMAN's."""

import shutil
from pathlib import Path

import numpy as np
import pytest

from walking.exceptions import ModelDefinitionError
from walking.robot.description import COMAN
from walking.robot.figures import (
    JOINT_COLUMNS,
    JOINT_TYPES,
    LINK_COLUMNS,
    JointRow,
    read_joint_table,
    read_link_table,
)

JOINTS = read_joint_table(COMAN / "joints.csv")
LINKS = read_link_table(COMAN / "links.csv")


@pytest.fixture()
def folder(tmp_path: Path) -> Path:
    """A copy of COMAN's two tables to break."""
    for name in ("joints.csv", "links.csv"):
        shutil.copy(COMAN / name, tmp_path / name)
    return tmp_path


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text, old
    path.write_text(text.replace(old, new, 1))


def test_comans_tables_have_every_row_in_the_files_order():
    lines = (COMAN / "joints.csv").read_text().splitlines()
    assert lines[0].split(",") == list(JOINT_COLUMNS)
    assert list(JOINTS) == [line.split(",")[0] for line in lines[1:]]
    lines = (COMAN / "links.csv").read_text().splitlines()
    assert lines[0].split(",") == list(LINK_COLUMNS)
    assert list(LINKS) == [line.split(",")[0] for line in lines[1:]]
    assert (len(JOINTS), len(LINKS)) == (55, 33)
    assert sum(j.type == "revolute" for j in JOINTS.values()) == 31


def test_comans_total_mass_is_the_documented_31_46_kg():
    assert sum(link.mass for link in LINKS.values()) == pytest.approx(31.4639, abs=1e-4)
    assert all(link.mass > 0 for link in LINKS.values())


def test_joint_rows_carry_axes_and_limits_when_they_move_and_none_when_fixed():
    for j in JOINTS.values():
        assert j.type in JOINT_TYPES
        assert len(j.pos) == 3 and len(j.rpy) == 3
        if j.type == "fixed":
            assert (j.axis, j.lower, j.upper) == (None, None, None)
        else:
            assert np.linalg.norm(j.axis) == pytest.approx(1.0, abs=1e-9)
            assert j.lower < j.upper and j.lower <= 0.0 <= j.upper


def test_the_documented_leg_figures():
    hip = JOINTS["LHipSag"]
    assert (hip.type, hip.parent, hip.child) == ("revolute", "Waist", "LHipMot")
    assert hip.pos == (0.0, 0.023, 0.0) and hip.axis == (0.0, 1.0, 0.0)
    assert (hip.lower, hip.upper) == (-1.9199, 0.7854)  # radians
    assert JOINTS["RHipSag"].pos == (0.0, -0.023, 0.0)
    assert JOINTS["LHipLat"].pos[1] == 0.0496 and JOINTS["RHipLat"].pos[1] == -0.0496
    thigh = -(JOINTS["LHipYaw"].pos[2] + JOINTS["LKneeSag"].pos[2])
    assert thigh == pytest.approx(0.2258)
    assert JOINTS["LAnkLat"].pos[2] == -0.201  # the shank
    assert JOINTS["l_sole_joint"].pos == (0.0, 0.0, -0.09)
    assert JOINTS["l_leg_ft_joint"].pos == (0.0, 0.0, -0.065)
    np.testing.assert_allclose(JOINTS["WaistLat"].axis, [np.cos(np.radians(20)), 0.0,
                                                        np.sin(np.radians(20))], atol=1e-10)


def test_a_rows_rotation_is_its_urdf_rpy():
    # The IMU is mounted with x_imu = y_waist, y_imu = z_waist, z_imu = x_waist.
    np.testing.assert_allclose(JOINTS["imu_joint"].rotation, [[0, 0, 1], [1, 0, 0], [0, 1, 0]],
                               atol=1e-11)
    np.testing.assert_array_equal(JOINTS["LHipSag"].rotation, np.eye(3))
    row = JointRow("j", "fixed", "a", "b", (0.0, 0.0, 0.0), (0.0, 0.0, np.pi / 2), None, None,
                   None)
    np.testing.assert_allclose(row.rotation @ [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], atol=1e-15)


def test_link_inertias_are_physical_in_fullinertia_order():
    waist = LINKS["Waist"]
    assert waist.com == (-0.026391145, -5.8216364e-4, 0.052632312)
    assert waist.inertia[:3] == (0.0051032982, 0.006241636, 0.0024517762)  # ixx iyy izz
    assert waist.inertia[3:] == (-5.7170981e-5, 0.0016920543, 1.7225949e-5)  # ixy ixz iyz
    for link in LINKS.values():
        ixx, iyy, izz, ixy, ixz, iyz = link.inertia
        matrix = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
        eig = np.linalg.eigvalsh(matrix)
        assert eig.min() > 0, link.name
        assert eig.sum() - 2 * eig.max() >= -1e-9, link.name  # the triangle inequality


def test_a_broken_table_names_the_file_and_the_line(folder):
    joints, links = folder / "joints.csv", folder / "links.csv"
    edit(joints, "LHipSag,revolute,Waist,LHipMot,0.0,0.023", "LHipSag,revolute,Waist,LHipMot,0.0,x")
    with pytest.raises(ModelDefinitionError, match=r"joints\.csv, line 10: y = 'x' is not a "
                                                   r"number"):
        read_joint_table(joints)
    links.write_text("link,mass_kg\nWaist,1.0\n")
    with pytest.raises(ModelDefinitionError, match=r"links\.csv: missing column\(s\) com_x"):
        read_link_table(links)
    links.unlink()
    with pytest.raises(ModelDefinitionError, match=r"links\.csv: no such file"):
        read_link_table(links)


def test_a_bad_type_or_a_repeated_name_is_refused(folder):
    joints, links = folder / "joints.csv", folder / "links.csv"
    edit(joints, "LHipSag,revolute", "LHipSag,prismatic")
    with pytest.raises(ModelDefinitionError, match=r"line 10: joint 'LHipSag' has type "
                                                   r"'prismatic'; allowed: revolute, fixed"):
        read_joint_table(joints)
    edit(joints, "LHipSag,prismatic", "RHipSag,revolute")
    with pytest.raises(ModelDefinitionError, match=r"line 10: joint 'RHipSag' appears twice"):
        read_joint_table(joints)
    edit(links, "DWL,", "Waist,")
    with pytest.raises(ModelDefinitionError, match=r"links\.csv, line 3: link 'Waist' appears "
                                                   r"twice"):
        read_link_table(links)


def test_a_revolute_joint_needs_its_limits_and_a_fixed_one_does_not(folder):
    joints = folder / "joints.csv"
    edit(joints, "0,1,0,-1.9199,0.7854", "0,1,0,,0.7854")  # RHipSag's lower limit
    with pytest.raises(ModelDefinitionError, match=r"line 9: lower_rad = '' is not a number"):
        read_joint_table(joints)
    (folder / "one.csv").write_text(",".join(JOINT_COLUMNS) + "\nf,fixed,a,b,1,2,3,0,0,0,,,,,\n")
    row = read_joint_table(folder / "one.csv")["f"]
    assert row.pos == (1.0, 2.0, 3.0) and row.axis is None


def test_a_table_that_is_not_text_is_refused(folder):
    (folder / "links.csv").write_bytes(b"\xff\xfe\x00link")
    with pytest.raises(ModelDefinitionError, match=r"links\.csv: cannot read it"):
        read_link_table(folder / "links.csv")

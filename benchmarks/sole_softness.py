"""Do the tiles' results hang on how hard the soles are? A sensitivity, not a setting.

COMAN's figures give the soles' size, not their hardness: the packaged robot keeps
the MuJoCo prototype's contact time constant, ``sole_solref = [0.005, 1.0]`` in
``walking/robots/coman/robot.toml`` (MuJoCo's own default is 0.02 s; the soles have
geom priority, so theirs holds on the tiles). This writes a copy of that robot
description with another time constant, ``<--out>/coman_solref_<T>/``, and runs
``terrain_variant.py``'s comparison with ``robot.description`` set to it: per model,
the falls per metre on the tiles against the packaged robot's, and the models
against each other in each arm. ``docs/terrain.md`` ("New ideas after the leads ran
out") has the figures. Run from the repository root (about as long as
``terrain_variant.py``):

    python benchmarks/sole_softness.py [--time-constant 0.02] [--seeds 1005-1044]
        [--models lipm,three_mass]

The copy is an ordinary robot description, for any experiment:
``tmh run experiments/push.toml --set robot.description=<the copy>``.
"""

import argparse
import re
import shutil
from pathlib import Path

from terrain_variant import MODELS, ROOT, compare, seeds

PACKAGED = ROOT / "walking" / "robots" / "coman"
SOLREF = re.compile(r"^sole_solref = \[[^\]]*\]$", re.MULTILINE)


def sole_copy(time_constant_s: float, out: Path) -> Path:
    """The packaged COMAN with the soles' contact time constant ``time_constant_s``
    [s] (damping ratio unchanged, 1), written under ``out``; its folder."""
    text = (PACKAGED / "robot.toml").read_text()
    if len(SOLREF.findall(text)) != 1:
        raise SystemExit(f"{PACKAGED / 'robot.toml'}: expected one sole_solref line")
    folder = out / f"coman_solref_{time_constant_s:g}"
    shutil.copytree(PACKAGED, folder, dirs_exist_ok=True,
                    ignore=shutil.ignore_patterns("__pycache__"))
    (folder / "robot.toml").write_text(
        SOLREF.sub(f"sole_solref = [{time_constant_s!r}, 1.0]", text))
    return folder


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--time-constant", type=float, default=0.02,
                        help="the soles' contact time constant [s] (default 0.02)")
    parser.add_argument("--seeds", type=seeds, default=seeds("1005-1044"))
    parser.add_argument("--models", default=",".join(MODELS),
                        help=f"comma-separated (default {','.join(MODELS)})")
    parser.add_argument("--out", type=Path, default=ROOT / "runs" / "terrain_variant")
    args = parser.parse_args()
    if not args.time_constant > 0:
        raise SystemExit("--time-constant must be positive [s]")
    folder = sole_copy(args.time_constant, args.out)
    print(f"soles' contact time constant {args.time_constant:g} s: {folder}")
    compare(args.seeds, args.models.split(","), args.out, [f"robot.description={folder}"])


if __name__ == "__main__":
    main()

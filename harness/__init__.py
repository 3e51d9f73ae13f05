"""The experiment harness: configs, the ``tmh`` CLI, trials, logs and reports.

Importing it pins the numerical kernels that NumPy and OpenBLAS pick by CPU (before
NumPy is imported; every trial worker inherits the environment): NumPy's AVX-512
kernels of ``sin``, ``cos`` and the like round differently in the last bit from
its AVX2 ones, and OpenBLAS's kernels for AVX-512 CPUs (SkylakeX) sum differently
from its Haswell ones. A trial on the tiles is chaotic, so a last bit grows into
another trial: on an AVX-512 host, one of Table 2's 90 terrain trials crossed or
fell depending on either library's kernels. Pinned to the AVX2 ones, Table 2 on
an AVX-512 host is bit for bit the one of an AVX2 host (README, "Table 2 on
COMAN"). OpenBLAS is pinned only on a CPU with AVX2 and FMA (Haswell's kernels
need them). A variable already set (empty: the library's own choice) is left as
it is; the run's provenance records what was used (:mod:`harness.log.provenance`).
"""

import os
from pathlib import Path


def cpuinfo(field: str) -> str | None:
    """The first ``field`` of Linux's ``/proc/cpuinfo`` ("flags", "model name"), or
    None where there is none."""
    try:
        with Path("/proc/cpuinfo").open() as f:
            for line in f:
                if line.startswith(field):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return None


def _has_avx2_fma() -> bool:
    """Whether the CPU has AVX2 and FMA."""
    return {"avx2", "fma"} <= set((cpuinfo("flags") or "").split())


#: The environment the harness sets unless already set: NumPy's dispatched targets
#: beyond AVX2 left out (NumPy >= 2.4 names; a name NumPy does not dispatch is
#: ignored with a warning, one this CPU lacks silently), and OpenBLAS on its
#: Haswell kernels where the CPU runs them.
KERNEL_ENV = {"NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR",
              **({"OPENBLAS_CORETYPE": "Haswell"} if _has_avx2_fma() else {})}

for _key, _value in KERNEL_ENV.items():
    os.environ.setdefault(_key, _value)

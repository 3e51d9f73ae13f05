"""The experiment harness: configs, the ``tmh`` CLI, trials, logs and reports.

Importing it pins NumPy's SIMD kernels (before NumPy is imported, and for every
trial worker, which inherits the environment): NumPy picks its kernels by CPU
when it is imported, and its AVX-512 kernels of ``sin``, ``cos`` and the like
round differently in the last bit from its AVX2 ones. A trial on the tiles is
chaotic, so a last bit grows into another trial: on an AVX-512 host, one of
Table 2's 90 terrain trials crossed or fell depending on the kernels. With the
AVX-512 targets left out, Table 2 on an AVX-512 host is bit for bit the one of
an AVX2 host (README, "Table 2 on COMAN"). An ``NPY_DISABLE_CPU_FEATURES``
already set (empty: every kernel) is left as it is; the run's provenance
records what NumPy used (:mod:`harness.log.provenance`).
"""

import os

#: The environment the harness sets unless already set: NumPy's dispatched
#: targets beyond AVX2 (NumPy >= 2.4 names; a name NumPy does not dispatch is
#: ignored with a warning, one this CPU lacks silently).
NUMPY_SIMD_ENV = {"NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR"}

for _key, _value in NUMPY_SIMD_ENV.items():
    os.environ.setdefault(_key, _value)

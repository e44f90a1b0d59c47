"""The slab kernel reproduces, bit for bit, the runs of tests/slab_reference_runs.py made by the kernel version
``slab-2`` before its speed work (digests in tests/data/slab_reference_digests.json): the stored heat and
gap records with that version in their job ids stay valid."""

import json
from pathlib import Path

from slab_reference_runs import digests

from deltagas.dsmc.slab import KERNEL_VERSION

_REF = json.loads((Path(__file__).parent / "data" / "slab_reference_digests.json").read_text())


def test_the_kernel_reproduces_the_reference_runs_bit_for_bit():
    assert KERNEL_VERSION == _REF["kernel"], "a new kernel version needs new reference digests"
    assert digests() == _REF["runs"]

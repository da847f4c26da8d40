"""sesac.provenance: the machine and versions a result records."""

from __future__ import annotations

import json

from sesac import provenance

CPUINFO = """processor\t: 0
vendor_id\t: AuthenticAMD
model name\t: AMD EPYC 9B45
flags\t\t: fpu sse sse2 avx fma avx2 avx512f avx512bw avx512_bf16
processor\t: 1
model name\t: another line the parser must not take
flags\t\t: fpu
"""


def test_machine_reads_the_first_cpus_model_and_its_vector_flags_in_a_fixed_order():
    m = provenance.machine(CPUINFO)
    assert m["cpu_model"] == "AMD EPYC 9B45"
    assert m["cpu_vector_flags"] == ["avx", "avx2", "fma", "avx512f", "avx512_bf16"]  # VECTOR_FLAGS' order
    assert m["cores"] >= 1 and isinstance(m["platform"], str)


def test_an_arm_cpuinfo_gives_its_features_and_an_empty_one_no_flags():
    assert provenance.machine("Features\t: fp asimd sve\n")["cpu_vector_flags"] == ["asimd", "sve"]
    assert provenance.machine("")["cpu_vector_flags"] == []


def test_versions_name_python_and_the_stack_and_none_for_what_is_missing():
    v = provenance.versions(("numpy", "no-such-distribution-here"))
    assert set(v) == {"python", "numpy", "no-such-distribution-here"}
    assert v["numpy"] and v["no-such-distribution-here"] is None
    assert set(provenance.versions()) == {"python", *provenance.STACK}
    json.dumps(provenance.versions())  # summary.json must be able to hold it

"""The machine record of a run: the CPU's model and kernel flags read off /proc/cpuinfo, the kernel
variables that are set, and the versions; the zoo writes it beside config.yml."""

import torch
import yaml

from sb3_hrl2e.common.machine import machine_info

CPUINFO = """processor\t: 0
vendor_id\t: GenuineIntel
model name\t: Intel(R) Xeon(R) Processor @ 2.60GHz
flags\t\t: fpu sse2 fma avx avx2 avx512f avx512bw

processor\t: 1
model name\t: Intel(R) Xeon(R) Processor @ 2.60GHz
flags\t\t: fpu sse2 fma avx avx2 avx512f avx512bw
"""


def test_the_cpu_its_kernel_flags_and_the_kernel_variables_are_recorded(tmp_path, monkeypatch):
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text(CPUINFO)
    monkeypatch.setenv("MKL_CBWR", "AVX2")
    monkeypatch.delenv("MKL_NUM_THREADS", raising=False)
    info = machine_info(str(cpuinfo))
    assert info["cpu"] == "Intel(R) Xeon(R) Processor @ 2.60GHz"
    assert info["cpu_flags"] == ["avx2", "avx512f", "fma"]
    assert info["environment"]["MKL_CBWR"] == "AVX2" and "MKL_NUM_THREADS" not in info["environment"]
    assert info["torch_threads"] == torch.get_num_threads()
    assert info["packages"]["torch"].split("+")[0] == torch.__version__.split("+")[0]
    assert info["packages"]["sb3-hrl2e"] is not None
    assert yaml.safe_load(yaml.safe_dump(info)) == info


def test_without_cpuinfo_the_record_still_names_a_processor(tmp_path):
    info = machine_info(str(tmp_path / "absent"))
    assert info["cpu"] and info["cpu_flags"] == []

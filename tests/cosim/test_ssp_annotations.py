"""The exported SSP's vendor annotations: OMSimulator's first where it reads only the first one, complete
with a signal filter; libcosim still finds its fixed-step algorithm and runs the archive from it alone."""
import subprocess
import sys
import zipfile
from xml.etree import ElementTree as ET

import pytest

from cosim import ssp
from conftest import ROOT

NS = {"ssd": ssp.SSD, "ssc": ssp.SSC, "oms": ssp.OMS, "osp": ssp.OSP}

LIBCOSIM = """
import sys
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy import CosimLogging
CosimLogging.log_output_level(CosimLogging.CosimLogLevel.WARNING)
execution = CosimExecution.from_ssp_file(ssp_path=sys.argv[1])     # no step given: the annotation's
execution.step(3)
print(execution.status().current_time)
"""


def test_omsimulator_reads_its_annotations_first_and_libcosim_still_finds_its_own(tmp_path, fmu_dir):
    archive = tmp_path / "t.ssp"
    ssp.export(ROOT / "scenarios" / "thrust_observer.yaml", archive, fmu_dir=fmu_dir)
    root = ET.fromstring(zipfile.ZipFile(archive).read("SystemStructure.ssd"))
    first = root.find("ssd:DefaultExperiment/ssd:Annotations", NS)[0]
    assert first.get("type") == "org.openmodelica"
    info = first.find("oms:Annotations/oms:SimulationInformation", NS)
    assert info.attrib == {"resultFile": "thrust_observer_res.csv", "loggingInterval": "0", "bufferSize": "1",
                           "signalFilter": ".*"}
    system_first = root.find("ssd:System/ssd:Annotations", NS)[0]
    assert system_first.get("type") == "org.openmodelica"
    assert system_first.find("oms:Annotations/oms:SimulationInformation/oms:FixedStepMaster", NS) is not None
    pytest.importorskip("libcosimpy")
    # in a child process, as cosim.ssp runs libcosim (a process that ran fmpy and libcosim may abort at exit)
    proc = subprocess.run([sys.executable, "-c", LIBCOSIM, str(archive)], capture_output=True, text=True,
                          timeout=300, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert int(proc.stdout.split()[-1]) == 30_000_000           # 3 steps of the annotation's 0.01 s

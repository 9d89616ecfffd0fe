"""Safe extraction of an .ssp archive into a folder reused while the archive (its digest, cosim/digest.py) is the same."""
import os
import shutil
import tempfile
import zipfile
from pathlib import Path

from ..errors import CosimError
from ..paths import FMU_DIR

DEFAULT_EXTRACT = FMU_DIR.parent / "ssp"       # beside the built FMUs, never in the current folder


def extract(path, sha, extract_to):
    """The folder an .ssp archive is extracted to (safely; reused while the archive is the same)."""
    from ..units import safe_extract
    if not zipfile.is_zipfile(path):
        raise CosimError("not an SSP archive (not a ZIP file)", where=str(path),
                         hint="give an .ssp archive, its extracted folder or its SystemStructure.ssd")
    target = Path(extract_to) if extract_to else DEFAULT_EXTRACT / f"{Path(path).stem}-{sha[:12]}"
    marker = target / ".extracted-sha256"
    if marker.is_file() and marker.read_text().strip() == sha:
        return target
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}-", dir=target.parent))
    try:
        try:
            safe_extract(path, tmp)
        except CosimError as exc:
            raise CosimError(exc.message.replace("FMU archive", "SSP archive"), where=str(path),
                             hint="this archive is unsafe to extract; export it again") from None
        except (zipfile.BadZipFile, OSError) as exc:
            raise CosimError(f"cannot extract the SSP archive: {exc}", where=str(path),
                             hint="the archive is damaged; export it again") from None
        (tmp / marker.name).write_text(sha + "\n")
        if target.exists():
            shutil.rmtree(target)
        os.replace(tmp, target)
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return target

"""The SystemStructure.ssd being read (SSP 1.0, "System Structure Description"): where it is, its
elements and their lines, how the SSP's files are named in messages, and the element readers every
part of `load` uses (children, number attributes, `source` URIs)."""
import hashlib
import math
from pathlib import Path, PurePosixPath
from urllib.parse import unquote, urlparse

from ..digest import file_sha256
from ..errors import CosimError
from .extract import extract
from .xml import SSD_NAME, local_name, parse, qname


class SsdDocument:
    """The .ssd of an SSP (archive, extracted folder or .ssd file), parsed with the line of every
    element; `loc` maps scenario key paths to where they were read, `notes` say what was taken from
    where."""

    def __init__(self, path, extract_to):
        self.path = path
        self.folder, file, archive_sha = _source(path, extract_to)
        self.in_archive = archive_sha is not None
        data = file.read_bytes()
        self.sha256 = archive_sha or hashlib.sha256(data).hexdigest()
        self.label = self.locate(file)
        self.root, self.lines = parse(data, self.label)
        self.loc = {(): self.label}
        self.notes = []

    def locate(self, file):
        """How a file of the SSP is named in messages: `archive.ssp:member` for archive members."""
        inside = Path(file).resolve()
        if self.in_archive and inside.is_relative_to(self.folder.resolve()):
            return f"{self.path}:{inside.relative_to(self.folder.resolve()).as_posix()}"
        return str(file)

    def at(self, el):
        return f"{self.label}:{self.lines.get(el)}"


def _source(path, extract_to):
    """(the SSP's folder, its .ssd, the archive's sha256 or None) of an archive (extracted), folder or .ssd."""
    if not path.exists():
        raise CosimError("no such file or folder", where=str(path),
                         hint="give an .ssp archive, its extracted folder or its SystemStructure.ssd")
    if path.is_dir():
        if not (path / SSD_NAME).is_file():
            raise CosimError(f"the folder has no {SSD_NAME}", where=str(path),
                             hint="give the folder an SSP was extracted to, or the .ssd file itself")
        return path, path / SSD_NAME, None
    if path.suffix.lower() == ".ssd":
        return path.parent, path, None
    sha256 = file_sha256(path)
    folder = extract(path, sha256, extract_to)
    if not (folder / SSD_NAME).is_file():
        raise CosimError(f"the archive has no {SSD_NAME} at its root", where=str(path),
                         hint="an SSP archive holds SystemStructure.ssd and resources/")
    return folder, folder / SSD_NAME, sha256


def children(parent, local):
    """The children of `parent`'s ssd:`local` element (none if it has none)."""
    box = parent.find(qname("ssd", local))
    return [] if box is None else list(box)


def float_attr(ssd, el, name, default=None):
    """A finite number attribute of an .ssd element; `default` if it is absent (required if None)."""
    text = el.get(name)
    if text is None:
        if default is None:
            raise CosimError(f"<{local_name(el.tag)}> has no {name} attribute", where=ssd.at(el))
        return default
    try:
        value = float(text)
    except ValueError:
        raise CosimError(f"{name}={text!r} of <{local_name(el.tag)}> is not a number",
                         where=ssd.at(el), hint="write a decimal number") from None
    if not math.isfinite(value):
        raise CosimError(f"{name}={text!r} of <{local_name(el.tag)}> is not finite", where=ssd.at(el))
    return value


def resolve_source(ssd, source, el):
    """The file a `source` URI of an .ssd element names: relative (inside the SSP) or a file: URI."""
    where = ssd.at(el)
    parsed = urlparse(source)
    if parsed.scheme == "file":
        path = Path(unquote(parsed.path))
    elif parsed.scheme and len(parsed.scheme) > 1:
        raise CosimError(f"component source {source!r}: only relative paths and file: URIs are supported",
                         where=where, hint="put the FMU into the archive under resources/")
    else:
        pure = PurePosixPath(unquote(source))
        path = ssd.folder / pure
        if pure.is_absolute() or ".." in pure.parts or not path.resolve().is_relative_to(ssd.folder.resolve()):
            raise CosimError(f"component source {source!r} points outside the SSP", where=where,
                             hint="sources are paths inside the archive, e.g. resources/unit.fmu")
    if not path.is_file():
        raise CosimError(f"component source {source!r}: no such file in the SSP ({path})",
                         where=where, hint="add the FMU to the archive or fix the source path")
    return path

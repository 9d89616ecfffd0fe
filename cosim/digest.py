"""Content hashes of files: what an extracted SSP and a built Replay FMU are keyed by."""
import hashlib


def file_sha256(path):
    """The SHA-256 hex digest of the file's bytes, read in 1 MiB blocks."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()

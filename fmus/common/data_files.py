"""The units' own data files (fmus/*/*.yaml): YAML in the project, JSON inside an FMU.

The master and the in-process units read a data file as YAML with ruamel.yaml (imported only then), which
knows every key's line for the error messages. An FMU carries no ruamel.yaml: the build writes each data
file of a bundle as its JSON twin, `name.json` in place of `name.yaml` (cosim/build.py), which the standard
library reads. Both give the same plain values (dict, list, str, int, float, bool, None), so a unit's
defaults are the same numbers in-process and in its FMU (tests/cosim/test_data_twins.py).
"""
import json
from pathlib import Path


def own_file(path):
    """The file a unit reads for its own data file `path` (a .yaml beside its module): the JSON twin where
    the build wrote one (inside an FMU), else `path` itself."""
    twin = Path(path).with_suffix(".json")
    return twin if twin.is_file() else Path(path)


def load_plain(path):
    """The plain values of a data file: a .json with the standard library, any other with ruamel.yaml's safe
    loader."""
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    if path.suffix == ".json":
        return json.loads(text)
    from ruamel.yaml import YAML
    return YAML(typ="safe").load(text)

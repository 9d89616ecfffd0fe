"""The trial sets of the Hinsdale 2023 data (issue 28): the development set, on which alone anything is
fitted, tuned or looked at; every other trial of the data set is held out for an independent check
(`validate` replays them and writes their CSVs, `identify` refuses them)."""
from cosim.errors import CosimError

from .trials import trial_ids

DEV = ("_alt_001-0", "_alt_001-1", "_alt_001-2", "_alt_002-0", "_alt_002-1", "_alt_008-0", "_alt_008-1",
       "_alt_008-2", "_alt_009-0", "_alt_009-1", "_alt_011-0", "_alt_011-1", "_alt_011-2",
       "003-0", "003-1", "004-0", "004-1", "005-0", "005-1", "005-2", "005-3",
       "006-0", "006-1", "006-2", "006-3", "006-4", "009-0", "009-1",
       "012-0", "012-1", "012-2", "012-3", "014-0", "014-1", "014-2", "015-0", "015-1",
       "baseline1", "baseline2", "baseline3")
MOVING_DEV = tuple(i for i in DEV if not i.startswith("baseline"))


def resolve(data_dir, trials=None, which=None):
    """The trial IDs a command runs: `trials` ('ID,ID'), else the set `which` ('dev', 'all', 'held-out')."""
    known = trial_ids(data_dir)
    if trials:
        ids = [i.strip() for i in trials.split(",") if i.strip()]
        unknown = [i for i in ids if i not in known]
        if unknown:
            raise CosimError(f"no trial {', '.join(unknown)} in {data_dir}",
                             hint=f"the data set has {len(known)} trials, e.g. {', '.join(known[:5])}")
        return ids
    which = which or "dev"
    if which == "dev":
        missing = [i for i in DEV if i not in known]
        if missing:
            more = f" and {len(missing) - 5} more" if len(missing) > 5 else ""
            raise CosimError(f"{len(missing)} of the development set's {len(DEV)} trials are not in {data_dir} "
                             f"({', '.join(missing[:5])}{more})",
                             hint="DATA_DIR is the data set's `data/` folder (or its hinsdale-data-2023/); "
                                  "--set all or --trials ID,ID runs the trials it has")
        return list(DEV)
    if which == "all":
        return known
    if which == "held-out":
        return [i for i in known if i not in DEV]
    raise CosimError(f"unknown trial set {which!r}", hint="the sets are dev, held-out and all")


def require_dev(ids):
    """Refuse any held-out trial: nothing is fitted on them."""
    held = [i for i in ids if i not in DEV]
    if held:
        raise CosimError(f"trial(s) {', '.join(held)} are held out: identification fits the development set only",
                         hint="leave them out, or use --set dev")

"""The value types of the scenario schema: strict numbers and values, never NaN or infinite."""
import math
from typing import Annotated, Union

from pydantic import AfterValidator, StrictBool, StrictFloat, StrictInt, StrictStr


def _finite(value):
    """Refuse YAML's .nan and .inf: a unit would take them and the run fail later, far from the cause."""
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"{value} is not a finite number: give a finite value")
    return value


Number = Annotated[Union[StrictInt, StrictFloat], AfterValidator(_finite)]
Value = Annotated[Union[StrictBool, StrictInt, StrictFloat, StrictStr], AfterValidator(_finite)]

"""The aircraft's world: mean wind and shear, Dryden turbulence, runway and terrain, ILS, radio altimeter.

Every function accepts CasADi SX/MX symbols or floats; parameters are read by name from a mapping
(``ParameterSet.symbols()[1]`` in a model, nominal floats in tests). Each module declares its
parameters as a :class:`models.parameters.ParameterSet`; :data:`ENVIRONMENT_PARAMETERS` joins them.
Frame (docs/models/rcam.md sec. 6): runway frame, x along the runway from the threshold in the landing direction,
y to the right of the centreline, h up from the threshold elevation.
"""

from models.environment.ils import ILS_PARAMETERS
from models.environment.radio_altimeter import RADIO_ALTIMETER_PARAMETERS
from models.environment.runway import RUNWAY_PARAMETERS
from models.environment.turbulence import TURBULENCE_PARAMETERS
from models.environment.wind import WIND_PARAMETERS

ENVIRONMENT_PARAMETERS = (WIND_PARAMETERS + TURBULENCE_PARAMETERS + RUNWAY_PARAMETERS + ILS_PARAMETERS
                          + RADIO_ALTIMETER_PARAMETERS)

__all__ = ["ENVIRONMENT_PARAMETERS"]

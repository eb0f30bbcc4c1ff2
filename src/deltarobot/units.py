"""Unit conversions to SI, in one place. Inside the package everything is SI and radians;
these turn the units people quote (inches, degrees, arcminutes, rpm) into it."""

from __future__ import annotations

import math

#: 1 in in m
INCH = 0.0254
#: 1 N·in in N·m
NEWTON_INCH = 0.0254
#: 1° in rad
DEGREE = math.pi / 180.0
#: 1 arcmin in rad
ARCMIN = DEGREE / 60.0
#: 1 rpm in rad/s
RPM = 2.0 * math.pi / 60.0

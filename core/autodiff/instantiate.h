// Explicit instantiation of an op template for the two element types (float, double).
#pragma once

#define G2P_INSTANTIATE_FOR_FLOATS(MACRO) MACRO(float) MACRO(double)

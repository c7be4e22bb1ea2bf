#pragma once
// The spelling plugins include for declared parameters (ParamDecl, ParamValue, ParamSet): they are the
// configuration layer's (config/params.h), which the scene's types and the schema build on too.
//
// Thread safety: as config/params.h.

#include "auvlab/config/params.h"

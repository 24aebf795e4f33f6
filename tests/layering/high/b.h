// Layering fixture: a high module using the low one (allowed).
#pragma once
#include "low/a.h"

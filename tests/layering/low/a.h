// Layering fixture: a low module that reaches up into a high one.
#pragma once
#include "high/b.h"

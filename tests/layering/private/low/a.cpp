// low: its own private header is allowed here.
#include "low/a.h"
#include "low/detail/impl.h"

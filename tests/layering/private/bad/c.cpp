// Forbidden: another module's private header.
#include "low/detail/impl.h"

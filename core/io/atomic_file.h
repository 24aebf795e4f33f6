// AtomicFile and OutputFileError live in core/os (they are not about any file format); this
// path still includes them for the code that names it.
#pragma once

#include "core/os/atomic_file.h"

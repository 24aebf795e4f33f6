// bad: a private header.
#pragma once

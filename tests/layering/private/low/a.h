// low: a public header.
#pragma once

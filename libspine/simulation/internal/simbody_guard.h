#pragma once
// Include first in every translation unit that includes Simbody.
//
// Debian's Simbody 3.7 was compiled without NDEBUG, and its headers change the
// layout of State's cache entries with NDEBUG (SimTKcommon/internal/
// StateImpl.h). A translation unit that sees NDEBUG then disagrees with the
// library about object sizes and crashes in realizeTopology(). The top-level
// CMakeLists.txt strips -DNDEBUG; this guard makes a regression a compile
// error instead of a crash.
#ifdef NDEBUG
#error "libspine: Simbody translation units must not be compiled with NDEBUG (see simbody_guard.h)"
#endif

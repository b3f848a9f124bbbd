// Offscreen rendering needs an X server (Debian's VTK is built for X only). When DISPLAY is unset,
// EnsureDisplay() starts a private Xvfb on a free display number for the life of the process.
#pragma once

#include <string>

namespace hullcap::report {

// Returns the display in use (":N"). Throws InputError with an operator-readable sentence when no
// display is set and Xvfb cannot be started (for example, the xvfb package is missing).
std::string EnsureDisplay();

}  // namespace hullcap::report

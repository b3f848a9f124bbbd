// Closes a window as a window manager does when the operator clicks its close button (an X
// client message WM_DELETE_WINDOW), for the tests of the live window. Xlib is confined to the .cpp
// (its macros clash with GoogleTest's names).
#pragma once

namespace hullcap::testing {

// On the display of DISPLAY: waits up to `wait_s` for a window named `name`, then `after_s`, and
// asks it to close. False when no display could be opened or the window never appeared.
bool CloseWindowLater(const char* name, double wait_s, double after_s);

}  // namespace hullcap::testing

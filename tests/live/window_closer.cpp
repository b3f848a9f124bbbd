#include "tests/live/window_closer.h"

#include <X11/Xlib.h>

#include <chrono>
#include <cstring>
#include <thread>

namespace hullcap::testing {

namespace {

// The window named `name` at or under `w`, or 0.
Window FindWindow(Display* d, Window w, const char* name) {
  char* n = nullptr;
  if (XFetchName(d, w, &n) && n) {
    const bool match = std::strcmp(n, name) == 0;
    XFree(n);
    if (match) return w;
  }
  Window root = 0, parent = 0, *children = nullptr;
  unsigned int count = 0;
  if (!XQueryTree(d, w, &root, &parent, &children, &count)) return 0;
  Window found = 0;
  for (unsigned int i = 0; i < count && !found; ++i) found = FindWindow(d, children[i], name);
  if (children) XFree(children);
  return found;
}

}  // namespace

bool CloseWindowLater(const char* name, double wait_s, double after_s) {
  Display* d = XOpenDisplay(nullptr);
  if (!d) return false;
  Window w = 0;
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  while (!(w = FindWindow(d, DefaultRootWindow(d), name)) && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  if (w) {
    std::this_thread::sleep_for(std::chrono::duration<double>(after_s));
    XEvent e;
    std::memset(&e, 0, sizeof e);
    e.xclient.type = ClientMessage;
    e.xclient.window = w;
    e.xclient.message_type = XInternAtom(d, "WM_PROTOCOLS", True);
    e.xclient.format = 32;
    e.xclient.data.l[0] = long(XInternAtom(d, "WM_DELETE_WINDOW", False));
    e.xclient.data.l[1] = CurrentTime;
    XSendEvent(d, w, False, NoEventMask, &e);
    XFlush(d);
  }
  XCloseDisplay(d);
  return w != 0;
}

}  // namespace hullcap::testing

// Fuzz target: body template files ("hullcap-template/1", ParseTemplate).
// Contract: the text parses or is refused with InputError; nothing else may escape.
#include "skeleton/template_io.h"

#include "common/input_error.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    hullcap::ParseTemplate(text, "fuzz/template.json");
  } catch (const hullcap::InputError&) {
  }
  return 0;
}

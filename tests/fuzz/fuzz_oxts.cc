// libFuzzer target: OXTS packet lines and KITTI date-time lines.
#include <string>

#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace avslam;
  const std::string text(reinterpret_cast<const char*>(data), size);
  size_t start = 0;
  long line = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string l = text.substr(start, end - start);
    ++line;
    fuzz::ExpectOnlyInputError([&] {
      const OxtsPacket p = ParseOxtsLine(l, "fuzz", line);
      const double* v = &p.lat;
      for (int i = 0; i < 25; ++i) fuzz::CheckFinite(v[i], "non-finite OXTS field");
      const auto states = OxtsToNavStates({p, p});
      // Per component: the norm of finite large coordinates can overflow.
      for (int k = 0; k < 3; ++k) fuzz::CheckFinite(states[1].p_W(k), "non-finite OXTS position");
    });
    fuzz::ExpectOnlyInputError([&] { ParseKittiDateTime(l, "fuzz", line); });
    start = end + 1;
  }
  return 0;
}

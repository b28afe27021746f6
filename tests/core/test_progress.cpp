// Progress lines: plain mode prints fraction and ETA; quiet prints nothing.
#include <doctest/doctest.h>

#include <cstdio>
#include <regolith/core/progress.hpp>
#include <string>

namespace {
std::string run(regolith::Progress::Mode mode) {
  std::FILE* f = std::tmpfile();
  {
    regolith::Progress p(100, "test run", "steps", mode, f);
    p.plain_interval = 0.0;
    for (int i = 1; i <= 100; ++i) p.update(i);
  }
  std::rewind(f);
  std::string s;
  char buf[512];
  while (std::fgets(buf, sizeof buf, f)) s += buf;
  std::fclose(f);
  return s;
}
}  // namespace

TEST_CASE("plain progress prints labelled lines ending at 100% and quiet prints nothing") {
  const auto plain = run(regolith::Progress::Mode::plain);
  CHECK(plain.find("test run:") != std::string::npos);
  CHECK(plain.find("100.0%") != std::string::npos);
  CHECK(plain.find("ETA") != std::string::npos);
  CHECK(plain.find('\r') == std::string::npos);
  CHECK(run(regolith::Progress::Mode::quiet).empty());
  const auto term = run(regolith::Progress::Mode::terminal);
  CHECK(term.find('\r') != std::string::npos);
  CHECK(term.back() == '\n');
}

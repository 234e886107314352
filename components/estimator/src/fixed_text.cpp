#include "amc/estimator/fixed_text.hpp"

#include <cstdarg>
#include <cstdio>
#include <cstring>

namespace amc::estimator {

namespace {

// vsnprintf at the end of the buffer; a cut text ends in "...".
void append_to(std::array<char, FixedText::kCapacity>& buffer, std::size_t& size, const char* format, va_list args) {
  const std::size_t room = buffer.size() - size;
  if (room <= 1) return;
  const int n = std::vsnprintf(buffer.data() + size, room, format, args);
  if (n < 0) {
    buffer[size] = '\0';
    return;
  }
  if (static_cast<std::size_t>(n) < room) {
    size += static_cast<std::size_t>(n);
    return;
  }
  size = buffer.size() - 1;
  std::memcpy(buffer.data() + size - 3, "...", 3);
  buffer[size] = '\0';
}

}  // namespace

void FixedText::append(const char* format, ...) {
  va_list args;
  va_start(args, format);
  append_to(buffer_, size_, format, args);
  va_end(args);
}

}  // namespace amc::estimator

#pragma once

// Text of a fixed capacity written with printf formats, for what the
// estimator says (its reasons) without allocating after construction. Text
// beyond the capacity is cut, ending in "...".

#include <array>
#include <cstddef>
#include <string_view>

namespace amc::estimator {

class FixedText {
 public:
  static constexpr std::size_t kCapacity = 640;

  void clear() {
    size_ = 0;
    buffer_[0] = '\0';
  }
  // Appends printf(format, ...).
  void append(const char* format, ...) __attribute__((format(printf, 2, 3)));
  // Appends separator unless the text is empty: between the items of a list.
  void separate(const char* separator) {
    if (size_ > 0) append("%s", separator);
  }
  bool empty() const { return size_ == 0; }
  std::string_view view() const { return {buffer_.data(), size_}; }

 private:
  std::array<char, kCapacity> buffer_{};
  std::size_t size_ = 0;
};

}  // namespace amc::estimator

#pragma once
// An error that setting one option differently can fix, e.g. a scan read in the wrong units.
// The library words it in terms of the data; `option` names the option as its options struct or
// config does ("units", "points", "model") and `suggestion` is what to try ("mm or auto"; may be
// empty), so a front end that sets the option from a flag can point at that flag.

#include <string>
#include <utility>

#include "varen/model/error.h"

namespace varen {

class OptionError : public Error {
 public:
  OptionError(const Error& error, std::string option, std::string suggestion = "")
      : Error(error.what()), option_(std::move(option)), suggestion_(std::move(suggestion)) {}

  const std::string& option() const { return option_; }
  const std::string& suggestion() const { return suggestion_; }

 private:
  std::string option_;
  std::string suggestion_;
};

}  // namespace varen

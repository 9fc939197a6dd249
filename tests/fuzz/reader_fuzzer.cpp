// libFuzzer target for the model file readers. Inputs that start like a zip archive ("PK") go
// through ZipReader and, when they hold a data.pkl, the torch checkpoint reader; everything
// else through the restricted pickle reader. Any varen::Error is the expected outcome for bad
// input; a crash, sanitizer report, leak or other exception is a finding.

#include <cstddef>
#include <cstdint>
#include <string>

#include "varen/model/error.h"
#include "varen/model/io/pickle_reader.h"
#include "varen/model/io/torch_checkpoint.h"
#include "varen/model/io/zip_archive.h"

namespace {

// Touches every value of the tree the way the loaders do, so the consumers are fuzzed too.
void consume(const varen::model::PickleValue& value) {
  using varen::model::PickleKind;
  (void)value.type_name();
  if (value.kind == PickleKind::Array && value.array->dtype != varen::DType::Unicode) (void)value.array->to_doubles();
  if (value.kind == PickleKind::Sparse) (void)value.sparse->indptr.to_doubles();
  for (const auto& item : value.items) consume(*item);
  for (const auto& [key, item] : value.entries) {
    consume(*key);
    consume(*item);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    if (bytes.rfind("PK", 0) == 0) {
      const varen::ZipReader archive(bytes, "fuzz.zip");
      bool checkpoint = false;
      for (const auto& member : archive.members()) {
        checkpoint = checkpoint || member.find("data.pkl") != std::string::npos;
        (void)archive.read(member);
      }
      if (checkpoint) consume(*varen::model::read_torch_checkpoint(archive));
    } else {
      consume(*varen::model::read_pickle(bytes, "fuzz.pkl"));
    }
  } catch (const varen::Error&) {}
  return 0;
}

#include "varen/model/io/pickle_reader.h"

#include <cstdint>
#include <cstring>
#include <set>
#include <unordered_map>
#include <vector>

#include "varen/model/error.h"
#include "varen/model/io/atomic_file.h"
#include "varen/model/io/pickle_globals.h"

namespace varen::model {
namespace {

// Far above what model files use (they batch list items by 1000 and memoize each object
// once), low enough that a hostile stream of 1-byte DUP/PUT opcodes cannot exhaust memory.
constexpr std::size_t kMaxStackSize = std::size_t{1} << 22;
constexpr std::size_t kMaxMemoSize = std::size_t{1} << 22;
constexpr std::size_t kMaxLineLength = 256;

std::string latin1_to_utf8(const char* data, std::size_t size) {
  std::string out;
  out.reserve(size);
  for (std::size_t i = 0; i < size; ++i) {
    const auto c = static_cast<unsigned char>(data[i]);
    if (c < 0x80) {
      out.push_back(static_cast<char>(c));
    } else {
      out.push_back(static_cast<char>(0xC0 | (c >> 6)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3F)));
    }
  }
  return out;
}

class PickleMachine {
 public:
  PickleMachine(const std::string& bytes, const std::string& source, const PickleReadOptions& options)
      : bytes_(bytes), source_(source), options_(options) {
    budget_.remaining_bytes = 8 * static_cast<std::int64_t>(bytes.size()) + (std::int64_t{64} << 20);
  }

  PickleValuePtr run() {
    while (pos_ < bytes_.size()) {
      opcode_offset_ = pos_;
      const auto opcode = static_cast<unsigned char>(bytes_[pos_++]);
      if (opcode == '.') {
        if (stack_.empty()) fail("STOP with an empty stack");
        return stack_.back();
      }
      step(opcode);
    }
    fail("truncated: the pickle ends without a STOP opcode");
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw file_error(source_, "pickle offset " + std::to_string(opcode_offset_) + ": " + what);
  }

  const char* take(std::size_t count) {
    if (count > bytes_.size() - pos_)
      fail("truncated: needs " + std::to_string(count) + " bytes, " + std::to_string(bytes_.size() - pos_) + " remain");
    const char* data = bytes_.data() + pos_;
    pos_ += count;
    return data;
  }

  std::uint64_t read_uint(int size) {
    const auto* data = reinterpret_cast<const unsigned char*>(take(static_cast<std::size_t>(size)));
    std::uint64_t value = 0;
    for (int i = size - 1; i >= 0; --i) value = (value << 8) | data[i];
    return value;
  }

  std::string read_line() {
    const std::size_t end = bytes_.find('\n', pos_);
    if (end == std::string::npos) fail("truncated: a text argument has no end of line");
    if (end - pos_ > kMaxLineLength) fail("text argument longer than " + std::to_string(kMaxLineLength) + " bytes");
    std::string line = bytes_.substr(pos_, end - pos_);
    pos_ = end + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return line;
  }

  // A length prefix, checked against the remaining input before anything is allocated.
  std::size_t read_length(int size) {
    const std::uint64_t length = read_uint(size);
    if (length > bytes_.size() - pos_)
      fail("declared length " + std::to_string(length) + " exceeds the " + std::to_string(bytes_.size() - pos_) +
           " bytes that remain");
    return static_cast<std::size_t>(length);
  }

  void push(PickleValuePtr value) {
    if (stack_.size() >= kMaxStackSize) fail("stack grows beyond " + std::to_string(kMaxStackSize) + " entries");
    stack_.push_back(std::move(value));
  }

  PickleValuePtr pop() {
    if (stack_.size() <= stack_floor()) fail("stack underflow");
    PickleValuePtr value = std::move(stack_.back());
    stack_.pop_back();
    return value;
  }

  PickleValuePtr& top() {
    if (stack_.size() <= stack_floor()) fail("stack underflow");
    return stack_.back();
  }

  std::size_t stack_floor() const { return marks_.empty() ? 0 : marks_.back(); }

  std::vector<PickleValuePtr> pop_mark() {
    if (marks_.empty()) fail("no MARK on the stack");
    const std::size_t mark = marks_.back();
    marks_.pop_back();
    std::vector<PickleValuePtr> items(std::make_move_iterator(stack_.begin() + static_cast<std::ptrdiff_t>(mark)),
                                      std::make_move_iterator(stack_.end()));
    stack_.resize(mark);
    return items;
  }

  // Stores `child` inside `container`. Containers that are already inside another one are
  // never changed again, so the result has no cycles and its recorded depths are exact.
  void nest(PickleValue& container, const PickleValuePtr& child) {
    if (container.nested || &container == child.get())
      fail("the pickle changes a " + container.type_name() +
           " after nesting it (recursive structures are not supported)");
    child->nested = true;
    if (child->depth + 1 > container.depth) container.depth = child->depth + 1;
    if (container.depth > options_.max_depth)
      fail("nesting deeper than " + std::to_string(options_.max_depth) + " levels");
  }

  PickleValuePtr make_sequence(PickleKind kind, std::vector<PickleValuePtr> items) {
    auto value = make_pickle_value(kind);
    for (const auto& item : items) nest(*value, item);
    value->items = std::move(items);
    return value;
  }

  PickleValuePtr& container_for(PickleKind kind, const char* opcode) {
    PickleValuePtr& container = top();
    if (container->kind != kind) fail(std::string(opcode) + " on a " + container->type_name());
    return container;
  }

  void append_items(std::vector<PickleValuePtr> items, PickleKind kind, const char* opcode) {
    PickleValuePtr& list = container_for(kind, opcode);
    for (auto& item : items) {
      nest(*list, item);
      list->items.push_back(std::move(item));
    }
  }

  void set_items(std::vector<PickleValuePtr> items) {
    if (items.size() % 2 != 0) fail("SETITEMS with an odd number of stack items");
    PickleValuePtr& dict = container_for(PickleKind::Dict, "SETITEMS");
    for (std::size_t i = 0; i < items.size(); i += 2) {
      nest(*dict, items[i]);
      nest(*dict, items[i + 1]);
      dict->entries.emplace_back(std::move(items[i]), std::move(items[i + 1]));
    }
  }

  void memo_put(std::uint64_t index) {
    if (memo_.size() >= kMaxMemoSize && memo_.count(index) == 0)
      fail("memo grows beyond " + std::to_string(kMaxMemoSize) + " entries");
    memo_[index] = top();
  }

  void memo_get(std::uint64_t index) {
    const auto found = memo_.find(index);
    if (found == memo_.end()) fail("memo index " + std::to_string(index) + " was never stored");
    push(found->second);
  }

  PickleValuePtr make_int(std::int64_t value) {
    auto result = make_pickle_value(PickleKind::Int);
    result->integer = value;
    return result;
  }

  PickleValuePtr make_text(PickleKind kind, std::string text) {
    auto result = make_pickle_value(kind);
    result->text = std::move(text);
    return result;
  }

  // LONG1 / LONG4: little-endian two's complement.
  PickleValuePtr read_long(std::size_t size) {
    if (size > 8) fail("integer of " + std::to_string(size) + " bytes does not fit in 64 bits");
    const auto* data = reinterpret_cast<const unsigned char*>(take(size));
    std::uint64_t value = 0;
    for (std::size_t i = size; i-- > 0;) value = (value << 8) | data[i];
    if (size > 0 && size < 8 && (data[size - 1] & 0x80)) value |= ~std::uint64_t{0} << (8 * size);
    return make_int(static_cast<std::int64_t>(value));
  }

  PickleValuePtr parse_decimal(const std::string& line, bool allow_bool) {
    if (allow_bool && line == "01") {
      auto value = make_pickle_value(PickleKind::Bool);
      value->boolean = true;
      return value;
    }
    if (allow_bool && line == "00") return make_pickle_value(PickleKind::Bool);
    std::string digits = line;
    if (!digits.empty() && digits.back() == 'L') digits.pop_back();
    try {
      std::size_t used = 0;
      const long long value = std::stoll(digits, &used);
      if (used != digits.size()) throw std::invalid_argument(digits);
      return make_int(value);
    } catch (const std::exception&) {
      fail("bad or out-of-range integer literal '" + line + "'");
    }
  }

  void step(unsigned char opcode) {
    switch (opcode) {
      case 0x80: {  // PROTO
        const auto protocol = read_uint(1);
        if (protocol > 5) fail("unsupported pickle protocol " + std::to_string(protocol));
        break;
      }
      case 0x95:
        read_length(8);
        break;  // FRAME: only a hint for buffered readers.
      case '(':
        marks_.push_back(stack_.size());
        break;  // MARK
      case '0':
        pop();
        break;  // POP
      case '1':
        pop_mark();
        break;  // POP_MARK
      case '2':
        push(top());
        break;  // DUP
      case 'N':
        push(make_pickle_value(PickleKind::None));
        break;
      case 0x88:
      case 0x89: {  // NEWTRUE, NEWFALSE
        auto value = make_pickle_value(PickleKind::Bool);
        value->boolean = opcode == 0x88;
        push(value);
        break;
      }
      case 'J':
        push(make_int(static_cast<std::int32_t>(read_uint(4))));
        break;  // BININT
      case 'K':
        push(make_int(static_cast<std::int64_t>(read_uint(1))));
        break;  // BININT1
      case 'M':
        push(make_int(static_cast<std::int64_t>(read_uint(2))));
        break;  // BININT2
      case 0x8a:
        push(read_long(read_length(1)));
        break;  // LONG1
      case 0x8b:
        push(read_long(read_length(4)));
        break;  // LONG4
      case 'I':
        push(parse_decimal(read_line(), true));
        break;  // INT
      case 'L':
        push(parse_decimal(read_line(), false));
        break;     // LONG
      case 'G': {  // BINFLOAT: big-endian IEEE 754 double
        const auto* data = reinterpret_cast<const unsigned char*>(take(8));
        std::uint64_t bits = 0;
        for (int i = 0; i < 8; ++i) bits = (bits << 8) | data[i];
        auto value = make_pickle_value(PickleKind::Float);
        std::memcpy(&value->real, &bits, sizeof bits);
        push(value);
        break;
      }
      case 'F': {  // FLOAT (text)
        const std::string line = read_line();
        auto value = make_pickle_value(PickleKind::Float);
        try {
          std::size_t used = 0;
          value->real = std::stod(line, &used);
          if (used != line.size()) throw std::invalid_argument(line);
        } catch (const std::exception&) {
          fail("bad float literal '" + line + "'");
        }
        push(value);
        break;
      }
      case 'U': {  // SHORT_BINSTRING (Python 2 str, decoded as latin-1)
        const std::size_t size = read_length(1);
        push(make_text(PickleKind::String, latin1_to_utf8(take(size), size)));
        break;
      }
      case 'T': {  // BINSTRING
        const std::size_t size = read_length(4);
        push(make_text(PickleKind::String, latin1_to_utf8(take(size), size)));
        break;
      }
      case 'C':
      case 'B':
      case 0x8e:
      case 0x96: {  // SHORT_BINBYTES, BINBYTES, BINBYTES8, BYTEARRAY8
        const int width = opcode == 'C' ? 1 : opcode == 'B' ? 4 : 8;
        const std::size_t size = read_length(width);
        push(make_text(PickleKind::Bytes, std::string(take(size), size)));
        break;
      }
      case 0x8c:
      case 'X':
      case 0x8d: {  // SHORT_BINUNICODE, BINUNICODE, BINUNICODE8 (UTF-8)
        const int width = opcode == 0x8c ? 1 : opcode == 'X' ? 4 : 8;
        const std::size_t size = read_length(width);
        push(make_text(PickleKind::String, std::string(take(size), size)));
        break;
      }
      case ']':
        push(make_pickle_value(PickleKind::List));
        break;  // EMPTY_LIST
      case ')':
        push(make_pickle_value(PickleKind::Tuple));
        break;  // EMPTY_TUPLE
      case '}':
        push(make_pickle_value(PickleKind::Dict));
        break;  // EMPTY_DICT
      case 0x8f:
        push(make_pickle_value(PickleKind::Set));
        break;  // EMPTY_SET
      case 'l':
        push(make_sequence(PickleKind::List, pop_mark()));
        break;  // LIST
      case 't':
        push(make_sequence(PickleKind::Tuple, pop_mark()));
        break;  // TUPLE
      case 0x91:
        push(make_sequence(PickleKind::Set, pop_mark()));
        break;  // FROZENSET
      case 0x85:
      case 0x86:
      case 0x87: {  // TUPLE1, TUPLE2, TUPLE3
        const std::size_t count = opcode - 0x84u;
        std::vector<PickleValuePtr> items(count);
        for (std::size_t i = count; i-- > 0;) items[i] = pop();
        push(make_sequence(PickleKind::Tuple, std::move(items)));
        break;
      }
      case 'd': {  // DICT
        auto items = pop_mark();
        push(make_pickle_value(PickleKind::Dict));
        set_items(std::move(items));
        break;
      }
      case 'a': {  // APPEND
        auto item = pop();
        append_items({item}, PickleKind::List, "APPEND");
        break;
      }
      case 'e':
        append_items(pop_mark(), PickleKind::List, "APPENDS");
        break;
      case 0x90:
        append_items(pop_mark(), PickleKind::Set, "ADDITEMS");
        break;
      case 's': {  // SETITEM
        auto value = pop();
        auto key = pop();
        set_items({key, value});
        break;
      }
      case 'u':
        set_items(pop_mark());
        break;     // SETITEMS
      case 'c': {  // GLOBAL
        const std::string module = read_line();
        const std::string name = read_line();
        push(resolve_pickle_global(module, name, source_));
        break;
      }
      case 0x93: {  // STACK_GLOBAL
        auto name = pop();
        auto module = pop();
        if (module->kind != PickleKind::String || name->kind != PickleKind::String)
          fail("STACK_GLOBAL needs two strings, got " + module->type_name() + " and " + name->type_name());
        push(resolve_pickle_global(module->text, name->text, source_));
        break;
      }
      case 'R': {  // REDUCE
        auto args = pop();
        auto callable = pop();
        if (args->kind != PickleKind::Tuple) fail("REDUCE arguments are a " + args->type_name() + ", not a tuple");
        push(reduce_pickle_global(*callable, *args, budget_, source_));
        break;
      }
      case 0x81: {  // NEWOBJ
        auto args = pop();
        auto cls = pop();
        if (args->kind != PickleKind::Tuple) fail("NEWOBJ arguments are a " + args->type_name() + ", not a tuple");
        push(new_pickle_object(*cls, *args, source_));
        break;
      }
      case 0x92: {  // NEWOBJ_EX
        auto kwargs = pop();
        auto args = pop();
        auto cls = pop();
        if (args->kind != PickleKind::Tuple || kwargs->kind != PickleKind::Dict || !kwargs->entries.empty())
          fail("NEWOBJ_EX with keyword arguments is not supported");
        push(new_pickle_object(*cls, *args, source_));
        break;
      }
      case 'b': {  // BUILD
        auto state = pop();
        PickleValuePtr& object = top();
        if (object->nested) fail("BUILD on a " + object->type_name() + " that is already nested");
        if (object.get() == state.get()) fail("BUILD with an object as its own state");
        build_pickle_object(*object, *state, budget_, source_);
        if (object->depth > options_.max_depth)
          fail("nesting deeper than " + std::to_string(options_.max_depth) + " levels");
        break;
      }
      case 'q':
        memo_put(read_uint(1));
        break;  // BINPUT
      case 'r':
        memo_put(read_uint(4));
        break;  // LONG_BINPUT
      case 0x94:
        memo_put(memo_.size());
        break;  // MEMOIZE
      case 'p':
        memo_put(static_cast<std::uint64_t>(parse_decimal(read_line(), false)->integer));
        break;  // PUT
      case 'h':
        memo_get(read_uint(1));
        break;  // BINGET
      case 'j':
        memo_get(read_uint(4));
        break;  // LONG_BINGET
      case 'g':
        memo_get(static_cast<std::uint64_t>(parse_decimal(read_line(), false)->integer));
        break;     // GET
      case 'Q': {  // BINPERSID
        auto persistent_id = pop();
        if (!options_.persistent_load) fail("persistent ids are not allowed in this file");
        PickleValuePtr resolved = options_.persistent_load(*persistent_id);
        if (resolved->kind == PickleKind::Storage && resolved->storage->bytes &&
            charged_storages_.insert(resolved->storage.get()).second)
          budget_.remaining_bytes += 4 * static_cast<std::int64_t>(resolved->storage->bytes->size());
        push(std::move(resolved));
        break;
      }
      case 'P':
        fail("text persistent ids (PERSID) are not supported");
      case 0x82:
      case 0x83:
      case 0x84:
        fail("extension registry codes (EXT1/2/4) are not supported");
      case 0x97:
      case 0x98:
        fail("out-of-band buffers are not supported");
      case 'i':
      case 'o':
        fail("protocol 0/1 instance opcodes (INST/OBJ) are not supported");
      case 'S':
      case 'V':
        fail("protocol 0 text strings are not supported");
      default: {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02x", opcode);
        fail(std::string("unknown opcode ") + hex);
      }
    }
  }

  const std::string& bytes_;
  const std::string& source_;
  const PickleReadOptions& options_;
  std::size_t pos_ = 0;
  std::size_t opcode_offset_ = 0;
  std::vector<PickleValuePtr> stack_;
  std::vector<std::size_t> marks_;
  std::unordered_map<std::uint64_t, PickleValuePtr> memo_;
  PickleBudget budget_;
  std::set<const TorchStorage*> charged_storages_;
};

}  // namespace

PickleValuePtr read_pickle(const std::string& bytes, const std::string& source, const PickleReadOptions& options) {
  return PickleMachine(bytes, source, options).run();
}

PickleValuePtr read_pickle_file(const std::string& path, const PickleReadOptions& options) {
  return read_pickle(read_file(path), path, options);
}

}  // namespace varen::model

// A strict JSON reader (RFC 8259) that remembers the line of every value, so
// that a model loader can say where a bad value is, not only where the syntax
// breaks. Used by the chain-file loader (io/chain_file.hpp).
//
// Strict: no comments, no trailing commas, no NaN/Infinity literals, no
// duplicate keys in an object, numbers must be finite doubles, nesting at most
// 64 deep, nothing but whitespace after the top-level value. Strings are
// UTF-8; \uXXXX escapes (with surrogate pairs) are decoded to UTF-8.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace soadyn::json {

struct Value {
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };

  Type type = Type::kNull;
  int line = 0;  // 1-based line where the value starts
  bool boolean = false;
  double number = 0;
  std::string string;
  std::vector<Value> array;
  std::vector<std::pair<std::string, Value>> object;  // in file order, keys unique

  // Declared here and defaulted in json.cpp, where Value is complete: clang
  // with libstdc++ rejects the implicit ones (std::pair<…, Value> of an
  // incomplete type).
  Value() = default;
  Value(const Value&);
  Value(Value&&) noexcept;
  Value& operator=(const Value&);
  Value& operator=(Value&&) noexcept;
  ~Value();

  // The member called `key` of an object, or nullptr.
  const Value* find(std::string_view key) const;
};

// "null", "true or false", "a number", "a string", "an array", "an object".
std::string_view type_description(Value::Type type);

// Throws soadyn::ModelError "<source>:<line>: <what>" on malformed text.
Value parse(std::string_view text, const std::string& source);

}  // namespace soadyn::json

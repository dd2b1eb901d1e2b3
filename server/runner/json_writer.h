// A small streaming JSON writer (RFC 8259) with indentation, used for the
// resolved configuration (resolved_config.h; the results are protobuf JSON).
// The project has no JSON library outside protobuf, and the configuration is
// plain nested data, so a writer is all that is needed.
//
// Non-finite numbers are written as null: JSON has no NaN or Infinity, and a
// reader must see "not available" rather than fail to parse.
//
// Usage:
//   JsonWriter j;
//   j.BeginObject().NumberField("dt_s", 1e-5).Key("bins").BeginArray();
//   ... j.EndArray().EndObject();
//   std::string text = j.Take();
// REQUIRES: calls form a well-nested document (Key only inside an object,
// each Key followed by exactly one value). Misuse is a programming error;
// debug builds assert.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hxdem::server {

class JsonWriter {
 public:
  // indent: spaces per level; 0 writes compact one-line JSON.
  explicit JsonWriter(int indent = 2) : indent_(indent) {}

  JsonWriter& BeginObject();
  JsonWriter& EndObject();
  JsonWriter& BeginArray();
  JsonWriter& EndArray();
  JsonWriter& Key(std::string_view key);

  JsonWriter& String(std::string_view value);
  JsonWriter& Number(double value);
  JsonWriter& Int(int64_t value);
  JsonWriter& Bool(bool value);
  JsonWriter& Null();

  // Key + value in one call.
  JsonWriter& StringField(std::string_view key, std::string_view value) {
    return Key(key).String(value);
  }
  JsonWriter& NumberField(std::string_view key, double value) { return Key(key).Number(value); }
  JsonWriter& IntField(std::string_view key, int64_t value) { return Key(key).Int(value); }
  JsonWriter& BoolField(std::string_view key, bool value) { return Key(key).Bool(value); }

  // The document so far (complete once every container is closed).
  std::string Take() { return std::move(out_); }

  // `s` as a quoted JSON string literal.
  static std::string Quote(std::string_view s);

 private:
  struct Level {
    bool object;
    int count;
  };
  void BeforeValue();
  void NewLine();
  void Close(char bracket);

  int indent_;
  std::string out_;
  std::vector<Level> stack_;
  bool after_key_ = false;
};

}  // namespace hxdem::server

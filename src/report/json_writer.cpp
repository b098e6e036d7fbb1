/// @file
/// The JSON writer's out-of-line parts: the string stream's growth and hand-over, and the
/// escaped strings (json_writer.hpp).
#include "json_writer.hpp"

#include <rapidjson/stringbuffer.h>
#include <rapidjson/writer.h>

namespace leverarm::report::json {

std::string StringOut::take() && {
  if (sink_) {
    hand_over();
    return {};
  }
  text_.resize(size_);
  return std::move(text_);
}

void StringOut::hand_over() {
  if (size_ > 0) (*sink_)(std::string_view(text_.data(), size_));
  size_ = 0;
}

void StringOut::make_room(std::size_t count) {
  if (sink_ && size_ + count > kPiece) hand_over();
  if (size_ + count > text_.size()) text_.resize(std::max(2 * text_.size(), size_ + count + 4096));
  // With a sink, a piece is handed over when full (a larger reservation grows it once).
  limit_ = sink_ ? std::max(kPiece, size_ + count) : text_.size();
  limit_ = std::min(limit_, text_.size());
}

std::string quoted(std::string_view s) {
  rapidjson::StringBuffer buffer;
  rapidjson::Writer<rapidjson::StringBuffer> writer(buffer);
  writer.String(s.data(), static_cast<rapidjson::SizeType>(s.size()));
  return {buffer.GetString(), buffer.GetSize()};
}

void FlatObject::integers(std::vector<std::size_t> const& list, std::int64_t add) {
  text_ += '[';
  for (std::size_t k = 0; k < list.size(); ++k) {
    if (k > 0) text_ += ", ";
    integer(static_cast<std::int64_t>(list[k]) + add);
  }
  text_ += ']';
}

}  // namespace leverarm::report::json

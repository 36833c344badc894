#include "mrs/session/jsonl.hpp"

#include <fmt/format.h>

#include <istream>
#include <ostream>

namespace mrs::session {

std::optional<OperatorSource::Item> JsonlSource::next() {
  for (;;) {
    std::string line;
    bool over = false;
    bool any = false;
    std::size_t length = 0;
    for (int c; (c = in_.get()) != std::char_traits<char>::eof();) {
      any = true;
      if (c == '\n') break;
      ++length;
      if (line.size() < kMaxMessageBytes) {
        line.push_back(static_cast<char>(c));
      } else {
        over = true;  // read on to the end of the line, keeping nothing more
      }
    }
    if (!any) return std::nullopt;  // the end of the input
    ++line_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    Item item;
    item.line = line_;
    if (over) {
      item.error =
          ProtocolError{fmt::format("line {} is over the size limit: at least {} bytes, at most {}",
                                    line_, length, kMaxMessageBytes),
                        ""};
      return item;
    }
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    auto m = parse_message(line, operator_);
    if (!m) {
      item.error = m.error();
      return item;
    }
    if (const auto* hello = std::get_if<Hello>(&*m)) operator_ = hello->operator_id;
    item.message = std::move(*m);
    return item;
  }
}

void JsonlOutput::operator()(const nlohmann::json& j) {
  // Invalid UTF-8 from a client's strings is replaced, never thrown on.
  const auto text = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::lock_guard lock(mu_);
  out_ << text << '\n' << std::flush;
}

}  // namespace mrs::session

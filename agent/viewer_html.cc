// The viewer page's data as JSON and the page around it (see viewer_html.h).
#include "agent/viewer_html.h"

namespace agent {
namespace {

using nlohmann::json;

json step_json(const ViewStep& s) {
  json objects = json::array();
  for (const ViewObject& o : s.objects) {
    json j = {
        {"label", o.label}, {"box", {o.box.x0, o.box.y0, o.box.x1, o.box.y1}}, {"patch", o.patch}};
    if (o.attention >= 0.0f) j["att"] = o.attention;
    if (o.similarity >= -1.5f) {
      j["sim"] = o.similarity;
      j["hit"] = o.predicted_label;
    }
    objects.push_back(std::move(j));
  }
  json changes = json::array();
  for (const kitchen::StateChange& c : s.changes) changes.push_back({c.field, c.text});
  json j = {{"step", s.step},         {"reset", s.reset},     {"action", s.action},
            {"target", s.target},     {"ok", s.ok},           {"failure", s.failure},
            {"reward", s.reward},     {"success", s.success}, {"done", s.done},
            {"changes", changes},     {"frame", s.frame},     {"ego", s.ego},
            {"after", s.frame_after}, {"objects", objects},   {"hash", s.hash}};
  if (s.net.present) {
    json top = json::array();
    for (const ViewQ& q : s.net.top) top.push_back({q.action, q.q});
    j["net"] = {{"epsilon", s.net.epsilon},
                {"random", s.net.random},
                {"greedy", s.net.greedy},
                {"q", s.net.q_action},
                {"top", top},
                {"attention", s.net.attention},
                {"similarity", s.net.similarity}};
  }
  return j;
}

}  // namespace

std::string base64(const std::string& in) {
  static const char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16 |
                       static_cast<unsigned char>(in[i + 1]) << 8 |
                       static_cast<unsigned char>(in[i + 2]);
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += kAlphabet[v >> 6 & 63];
    out += kAlphabet[v & 63];
  }
  if (i < in.size()) {
    const bool two = i + 1 < in.size();
    const unsigned v = static_cast<unsigned char>(in[i]) << 16 |
                       (two ? static_cast<unsigned char>(in[i + 1]) << 8 : 0u);
    out += kAlphabet[v >> 18 & 63];
    out += kAlphabet[v >> 12 & 63];
    out += two ? kAlphabet[v >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

nlohmann::json viewer_json(const ViewDoc& doc) {
  json runs = json::array();
  for (const ViewRun& r : doc.runs) {
    json steps = json::array();
    for (const ViewStep& s : r.steps) steps.push_back(step_json(s));
    runs.push_back({{"title", r.title},
                    {"task", r.task},
                    {"step_penalty", r.step_penalty},
                    {"total_steps", r.total_steps},
                    {"initial_hash", r.initial_hash},
                    {"steps", steps}});
  }
  json images = json::array();
  for (const std::string& png : doc.images) images.push_back(base64(png));
  json j = {{"title", doc.title}, {"runs", runs}, {"images", images}, {"mime", "image/png"}};
  if (doc.diverge_step >= 0 || !doc.diverge_report.empty())
    j["diverge"] = {
        {"step", doc.diverge_step}, {"field", doc.diverge_field}, {"report", doc.diverge_report}};
  return j;
}

std::string viewer_html(const ViewDoc& doc) {
  const std::string data =
      viewer_json(doc).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string out = kViewerPageHead;
  out.reserve(out.size() + data.size() + 64 * 1024);
  // '<' only occurs inside JSON strings, where \u003c reads the same: no "</script>" or
  // "<!--" in a label can end the data element
  for (const char c : data) {
    if (c == '<')
      out += "\\u003c";
    else
      out += c;
  }
  out += kViewerPageTail;
  return out;
}

}  // namespace agent

// agent/viewer_html.h: the page embeds the document as JSON that reads back equal, no label
// can end its script element, and images are base64 data.
#include "agent/viewer_html.h"

#include <gtest/gtest.h>

#include <string>

namespace agent {
namespace {

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

ViewDoc small_doc(const std::string& label) {
  ViewDoc doc;
  doc.title = "t";
  ViewRun r;
  r.title = label;
  ViewStep s;
  s.step = 1;
  s.action = "Pickup";
  s.target = label;
  s.frame = 0;
  s.ego = 1;
  s.frame_after = 0;
  ViewObject o;
  o.label = label;
  o.box = {1, 2, 30, 40};
  o.patch = 1;
  o.attention = 0.25f;
  s.objects.push_back(o);
  s.changes.push_back({"sliced[3]", label + ".sliced false→true"});
  r.steps.push_back(s);
  doc.runs.push_back(r);
  doc.images = {std::string("\x89PNG\r\n", 6), std::string("\0\1\2", 3)};
  doc.diverge_step = 1;
  doc.diverge_field = "sliced[3]";
  return doc;
}

TEST(ViewerHtml, Base64) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64(std::string("\xff\xfe\0", 3)), "//4A");
}

TEST(ViewerHtml, LabelsCannotEndTheDataElement) {
  const std::string evil = "</script><script>alert(1)</script><!--";
  const std::string html = viewer_html(small_doc(evil));
  const std::string plain = viewer_html(small_doc("Bread_1"));
  EXPECT_EQ(count(html, "</script>"), count(plain, "</script>"));
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  EXPECT_EQ(html.find("<!--"), std::string::npos);
}

TEST(ViewerHtml, EmbeddedJsonReadsBackEqual) {
  const ViewDoc doc = small_doc("Bread \"1\" & <b>");
  const std::string html = viewer_html(doc);
  const std::string open = "<script type=\"application/json\" id=\"data\">";
  const std::size_t b = html.find(open);
  ASSERT_NE(b, std::string::npos);
  const std::size_t e = html.find("</script>", b);
  const nlohmann::json j = nlohmann::json::parse(html.substr(b + open.size(), e - b - open.size()));
  EXPECT_EQ(j, viewer_json(doc));
  EXPECT_EQ(j["runs"][0]["steps"][0]["objects"][0]["label"], "Bread \"1\" & <b>");
  EXPECT_EQ(j["runs"][0]["steps"][0]["changes"][0][0], "sliced[3]");
  EXPECT_EQ(j["images"][1], "AAEC");
  EXPECT_EQ(j["diverge"]["step"], 1);
  EXPECT_FALSE(j["runs"][0]["steps"][0].contains("net")) << "no checkpoint, no network outputs";
  // nothing is fetched: no http(s) URL, no external script or stylesheet
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("src=\""), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
}

}  // namespace
}  // namespace agent

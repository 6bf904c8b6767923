// The episode viewer page: one self-contained HTML file (no server, no network, images as
// data: URIs) that shows an agent::ViewDoc step by step (docs/viewer.md).
//
//   std::string html = agent::viewer_html(doc);         // doc: agent/episode_view.h
//   nlohmann::json j = agent::viewer_json(doc);         // what the page embeds
//
// The page embeds the document as JSON in a <script type="application/json"> element
// (every '<' escaped, so no label can end it) and fills <pre id="summary"> with what it
// computed after loading: {"steps", "runs", "images", "images_decoded", "net_steps" (steps
// of the first run with network outputs), "diverge_step"
// (the first step whose data, observation or action differ between the two runs, -1: none),
// "diverge_reported" (kitchen::diff_traces' step), "step" (the step shown), "errors"}.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "agent/episode_view.h"

namespace agent {

nlohmann::json viewer_json(const ViewDoc& doc);
std::string viewer_html(const ViewDoc& doc);
// Standard base64 (RFC 4648, with padding).
std::string base64(const std::string& bytes);

// The page's HTML, CSS and script around the data (agent/viewer_page.cc).
extern const char* const kViewerPageHead;  // up to the data element's content
extern const char* const kViewerPageTail;  // after it

}  // namespace agent

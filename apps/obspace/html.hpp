#pragma once
// The plan viewer for people: one self-contained HTML file (inline SVG, plain JavaScript, no
// network) with a time slider and a play button.

#include <string>

#include <obspace/experiments/runner.hpp>

namespace obspace::cli {

/// Writes the report as an HTML page: one panel per method with the world, start and goal, its
/// planned paths (coloured by time, the key is the slider's track) and the ego's flown tracks of
/// the first episode (dashed; MethodResult::flown), and, at the slider's time, the method's
/// obstacle spaces (the tubes' cross-sections in moving scenes), the planned ego (magenta disc of
/// the separation radius), the flown ego (black ring) and the true obstacle positions of the
/// example flights (dots). The page opens at the time in its URL's fragment (#t=12.5, seconds)
/// and exposes window.obspaceViewer {times, show(frame), frame()} for scripts. footer: one line
/// at the bottom (provenance). Throws InvalidInput if the file cannot be written.
void writePlanHtml(const std::string& path, const experiments::PlanReport& report,
                   const std::string& footer = "");

}  // namespace obspace::cli

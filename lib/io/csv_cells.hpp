#pragma once
// The cells of rpbc's CSV reports (samples.csv, sensitivity.csv, sweep.csv, history.csv,
// pareto.csv) and the numbers quoted in their messages: one format for all of them.
#include <string>
#include <string_view>

namespace rpbc::io {

// The shortest text that reads back as the same double (std::to_chars): reports show exactly
// the numbers computed and compared. NaN is "nan" (never "-nan"), infinities "inf"/"-inf".
std::string shortest_number(double x);

// A number cell: shortest_number, except that NaN (no value) is an empty cell.
void append_number_cell(std::string& out, double x);
std::string number_cell(double x);

// A text cell: quoted (RFC 4180, "" for ") when it holds a comma, a quote or a line break; a
// line break becomes a space so that every row is one line.
void append_text_cell(std::string& out, std::string_view s);
std::string text_cell(std::string_view s);

}  // namespace rpbc::io

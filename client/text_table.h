// Plain-text tables and CSV lines, the building blocks of `hxdem results`,
// `hxdem list` and `hxdem status` output. No proto here: the formatters that
// know the messages (results_format.h, job_format.h) build on these.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace hxdem::cli {

// A table with a header row and a rule under it. Columns are as wide as their
// widest cell; cells that look like numbers are right-aligned so decimal
// columns line up, text is left-aligned.
class TextTable {
 public:
  explicit TextTable(std::vector<std::string> headers);

  // A short row is padded with empty cells; extra cells are dropped.
  void AddRow(std::vector<std::string> cells);

  bool empty() const { return rows_.empty(); }

  // Each line ends with '\n'; trailing spaces are trimmed.
  std::string Render() const;

 private:
  std::vector<std::string> headers_;
  std::vector<std::vector<std::string>> rows_;
};

// True for "12", "-3.5", "1.2e-4", "53.6%", "n/a" (placeholders align like numbers).
bool LooksNumeric(std::string_view s);

// RFC 4180: quotes a field containing a comma, quote, CR or LF; doubles quotes.
std::string CsvField(std::string_view s);

// Fields joined by commas, ending with '\n'.
std::string CsvLine(const std::vector<std::string>& fields);

// `v` with `decimals` digits after the point; "n/a" when not finite
// (e.g. the residence time of a tracer that never left). A value that rounds
// to zero prints without a sign ("0.00", never "-0.00").
std::string FormatFixed(double v, int decimals);

// `v` with `digits` significant digits, "%g" style ("4.294e-05", "2000");
// "n/a" when not finite.
std::string FormatSignificant(double v, int digits);

// Shortest round-trip text for CSV/JSON-like output ("%.17g" trimmed); "nan" stays "nan".
std::string FormatExact(double v);

}  // namespace hxdem::cli

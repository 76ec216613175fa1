#include <catch2/catch.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "io/csv_cells.hpp"
#include "io/csv_writer.hpp"

using rpbc::io::CsvWriter;

namespace {

std::uint64_t bits(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out(1);
  for (char c : line) {
    if (c == ',') {
      out.emplace_back();
    } else {
      out.back().push_back(c);
    }
  }
  return out;
}

}  // namespace

TEST_CASE("io: CSV numbers round-trip doubles exactly", "[io]") {
  using L = std::numeric_limits<double>;
  std::vector<double> values = {0.0,         -0.0,          1.0,
                                0.1,         -1.0 / 3.0,    1e300,
                                L::max(),    L::min(),      L::denorm_min(),
                                L::lowest(), L::infinity(), -L::infinity()};
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<std::uint64_t> any;
  while (values.size() < 1000) {
    std::uint64_t b = any(rng);
    double x;
    std::memcpy(&x, &b, sizeof x);
    if (!std::isnan(x)) values.push_back(x);
  }

  std::ostringstream out;
  CsvWriter csv(out, {"a", "b", "c", "d"});
  for (std::size_t i = 0; i < values.size(); i += 4) csv.row(&values[i], 4);

  std::istringstream in(out.str());
  std::string line;
  REQUIRE(std::getline(in, line));
  CHECK(line == "a,b,c,d");
  std::size_t k = 0;
  while (std::getline(in, line)) {
    const auto fields = split(line);
    REQUIRE(fields.size() == 4);
    for (const std::string& f : fields) {
      double x = 0;
      const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), x);
      REQUIRE(ec == std::errc());
      REQUIRE(end == f.data() + f.size());
      REQUIRE(bits(x) == bits(values[k]));
      ++k;
    }
  }
  CHECK(k == values.size());
}

TEST_CASE("io: CSV writes NaN as nan and uses shortest forms", "[io]") {
  std::ostringstream out;
  CsvWriter csv(out, {"t", "x", "y"});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<double> row = {0.1, nan, -nan};
  csv.row(row);
  CHECK(out.str() == "t,x,y\n0.1,nan,nan\n");
}

TEST_CASE("io: CSV row/header column mismatch throws logic_error", "[io]") {
  std::ostringstream out;
  CsvWriter csv(out, {"t", "x"});
  const double v[3] = {1, 2, 3};
  CHECK_THROWS_AS(csv.row(v, 3), std::logic_error);
  CHECK_THROWS_AS(csv.row(v, 1), std::logic_error);
  CHECK_THROWS_AS(CsvWriter(out, {}), std::logic_error);
}

TEST_CASE("io: CSV header quotes names containing separators", "[io]") {
  std::ostringstream out;
  CsvWriter csv(out, {"q[0]", "a,b", "say \"hi\""});
  CHECK(out.str() == "q[0],\"a,b\",\"say \"\"hi\"\"\"\n");
}

TEST_CASE("io: report cells are shortest round-trip numbers, NaN an empty cell", "[io]") {
  using rpbc::io::number_cell;
  using rpbc::io::shortest_number;
  using rpbc::io::text_cell;
  std::mt19937_64 rng(7);
  for (int i = 0; i < 2000; ++i) {
    double x;
    const std::uint64_t b = rng();
    std::memcpy(&x, &b, sizeof x);
    if (!std::isfinite(x)) continue;
    const std::string s = shortest_number(x);
    CHECK(bits(std::strtod(s.c_str(), nullptr)) == bits(x));
    CHECK(number_cell(x) == s);
  }
  CHECK(shortest_number(2500.0004) == "2500.0004");  // not "2500", as six digits would say
  CHECK(shortest_number(-std::numeric_limits<double>::quiet_NaN()) == "nan");
  CHECK(shortest_number(-INFINITY) == "-inf");
  CHECK(number_cell(NAN).empty());
  std::string row = "a,";
  rpbc::io::append_number_cell(row, NAN);
  rpbc::io::append_number_cell(row, 0.1);
  CHECK(row == "a,0.1");
  CHECK(text_cell("plain") == "plain");
  CHECK(text_cell("a,b") == "\"a,b\"");
  CHECK(text_cell("say \"hi\"") == "\"say \"\"hi\"\"\"");
  CHECK(text_cell("two\nlines") == "\"two lines\"");
}

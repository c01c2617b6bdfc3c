// CSV tables with a header row (io/csv_table), then every column as numbers.
#include "io/csv_table.hpp"

#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldslam;
  io::CsvTable table;
  bool parsed = false;
  fuzz::ExpectOnlyCoreErrors([&] {
    table = io::ParseCsvTable(fuzz::Bytes(data, size), "fuzz.csv");
    parsed = true;
  });
  if (!parsed) return 0;
  for (const auto& row : table.rows)
    if (row.size() != table.header.size()) std::abort();
  for (const auto& name : table.header) {
    if (!table.ColumnIndex(name)) std::abort();
    fuzz::ExpectOnlyCoreErrors([&] { table.NumericColumn(name); });
  }
  // An unknown column takes the did-you-mean path.
  fuzz::ExpectOnlyCoreErrors([&] { table.NumericColumn("widht_m"); });
  return 0;
}

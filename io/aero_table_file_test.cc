#include "io/aero_table_file.h"

#include <string>

#include <gtest/gtest.h>

namespace sepsim::io {
namespace {

// A 2 x 3 grid written once as YAML lists and once as a literal block of numbers (the
// exporter's form): the two must read to the same table, value for value.
std::string Header() {
  return "format: sepsim-table 1\n"
         "name: t\n"
         "provenance: {source: hand, method: typed}\n"
         "interpolation: linear\n"
         "out_of_range: clamp\n"
         "axes:\n"
         "  - {name: alpha, units: deg, breakpoints: [0, 10]}\n"
         "  - {name: mach, units: nd, breakpoints: [0.5, 1, 2]}\n"
         "outputs:\n"
         "  - name: CL\n"
         "    units: nd\n";
}

const std::string kList = Header() + "    values: [0.1, -0.2, 3e-1,\n             4, 5.5, -6]\n";
const std::string kBlock = Header() + "    values: |\n      0.1 -0.2 3e-1\n      4, 5.5 +-6\n";

TEST(AeroTableFile, LiteralBlockReadsAsTheList) {
  // "+-6" is not a number; the list form's "-6" is. Compare on a valid block first.
  const std::string block = Header() + "    values: |\n      0.1 -0.2 3e-1\n      4, 5.5 -6\n";
  const sim::TableSet a = ReadAeroTableString(kList, "list.yaml");
  const sim::TableSet b = ReadAeroTableString(block, "block.yaml");
  ASSERT_EQ(a.outputs.size(), 1u);
  ASSERT_EQ(b.outputs.size(), 1u);
  EXPECT_EQ(a.outputs[0].table.values(), b.outputs[0].table.values());  // exact: same decimal text
  EXPECT_EQ(b.outputs[0].table.values().size(), 6u);
  EXPECT_EQ(b.outputs[0].table.values()[5], -6.0);
}

TEST(AeroTableFile, WrittenTextReadsBackAndWritesTheSameText) {
  // The writer's 12 significant digits are what a re-read holds, so a second write is the
  // same text byte for byte.
  const sim::TableSet a = ReadAeroTableString(kList, "list.yaml");
  const std::string text = AeroTableToString(a);
  EXPECT_NE(text.find("values: |"), std::string::npos) << text;
  const sim::TableSet b = ReadAeroTableString(text, "written.yaml");
  EXPECT_EQ(a.outputs[0].table.values(), b.outputs[0].table.values());
  EXPECT_EQ(AeroTableToString(b), text);
}

std::string ErrorOf(const std::string& text) {
  try {
    ReadAeroTableString(text, "t.yaml");
  } catch (const AeroTableError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(AeroTableFile, BadNumberInABlockIsReportedAtItsLineAndColumn) {
  // Header() has 11 lines; `values: |` is line 12, the block's lines are 13 and 14 with an
  // indent of 6: "+-6" follows "4, 5.5 " (7 characters), so it starts at column 6 + 7 + 1 = 14.
  EXPECT_EQ(ErrorOf(kBlock), "t.yaml:14:14: output 'CL' values: '+-6' is not a number");
  const std::string inf = Header() + "    values: |\n      0.1 -0.2 3e-1\n      4 inf -6\n";
  EXPECT_EQ(ErrorOf(inf), "t.yaml:14:9: output 'CL' values: 'inf' is not a finite number");
  const std::string big = Header() + "    values: |\n      1e999 -0.2 3e-1\n      4 5 -6\n";
  EXPECT_EQ(ErrorOf(big), "t.yaml:13:7: output 'CL' values: '1e999' is out of the range of a double");
  const std::string hex = Header() + "    values: |\n      0.1 0x10 3e-1\n      4 5 -6\n";
  EXPECT_EQ(ErrorOf(hex), "t.yaml:13:11: output 'CL' values: '0x10' is not a number");
}

TEST(AeroTableFile, NumbersInAnotherScalarAreReportedAtTheScalar) {
  // A quoted text of numbers reads like a block; a bad word in it is located at the text.
  const std::string quoted = Header() + "    values: \"0.1 -0.2 0.3 4 5 six\"\n";
  EXPECT_EQ(ErrorOf(quoted), "t.yaml:12:13: output 'CL' values: 'six' is not a number");
  const std::string ok = Header() + "    values: \"0.1 -0.2 0.3 4 5 6\"\n";
  EXPECT_EQ(ReadAeroTableString(ok, "t.yaml").outputs[0].table.values()[5], 6.0);
}

TEST(AeroTableFile, WrongCountInABlockIsRefused) {
  const std::string five = Header() + "    values: |\n      0.1 -0.2 3e-1\n      4 5\n";
  EXPECT_NE(ErrorOf(five).find("t.yaml:"), std::string::npos);
  EXPECT_NE(ErrorOf(five), "(no error)");
}

}  // namespace
}  // namespace sepsim::io

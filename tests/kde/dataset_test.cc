// SPDX-License-Identifier: MIT
#include "curio/kde/dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "curio/core/file.h"

namespace curio::kde {
namespace {

std::string Data(const std::string& name) { return std::string(CURIO_TEST_DATA_DIR) + "/kde/" + name; }

struct BadCase {
  const char* file;
  const char* message;  // expected Status::ToString() after the path prefix
};

class kde_DatasetBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(kde_DatasetBadInput, GivesLocatedMessage) {
  const BadCase& c = GetParam();
  const Result<Dataset> d = ReadCsvDataset(Data(c.file));
  ASSERT_FALSE(d.ok()) << c.file;
  EXPECT_EQ(d.error().code(), StatusCode::kInvalidData);
  EXPECT_EQ(d.error().ToString(), Data(c.file) + c.message);
}

INSTANTIATE_TEST_SUITE_P(
    Corpus, kde_DatasetBadInput,
    ::testing::Values(
        BadCase{"uci_short_row.csv", ":3: expected 3 fields (2 features and a class), got 2"},
        BadCase{"uci_nan.csv", ":2: field \"feature 1\": expected a finite number, got \"nan\""},
        BadCase{"uci_text.csv", ":2: field \"feature 1\": expected a finite number, got \"x7\""},
        BadCase{"uci_bad_class.csv", ":3: field \"class\": expected a class index in [0, 2), got \"2\""},
        BadCase{"uci_row_count.csv", ":1: header announces 3 rows, the file has 2"},
        BadCase{"empty.csv", ":1: empty file: expected a header line"},
        BadCase{"csv_empty_field.csv", ":3: field \"sat\": expected a finite number, got \"\""},
        BadCase{"csv_extra_field.csv", ":3: expected 3 fields as in the header, got 4"},
        // Labels and names go into the model file (JSON) and must come back unchanged.
        BadCase{"csv_label_not_utf8.csv", ":3: field \"colour\": label \"r\\xe7d\" is not UTF-8 text"},
        BadCase{"csv_header_not_utf8.csv", ":1: column name 2 is not UTF-8 text"}));

TEST(kde_Dataset, ReadsHeaderedCsvWithNamedLabels) {
  const Result<Dataset> d = ReadCsvDataset(Data("csv_good.csv"));
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->format, "csv");
  EXPECT_EQ(d->dim(), 2);
  EXPECT_EQ(d->class_names, (std::vector<std::string>{"red", "green"}));
  EXPECT_EQ(d->y, (std::vector<int>{0, 1, 0}));
  CsvOptions o;
  o.label_column = "colour";
  EXPECT_EQ(ReadCsvDataset(Data("csv_good.csv"), o).error().ToString(),
            Data("csv_good.csv") + ":1: no column named \"colour\" in the header");
}

TEST(kde_Dataset, ReadsTheUciFixtures) {
  const std::string dir = std::string(CURIO_FIXTURES_DIR) + "/uci";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "fixtures absent: " << dir;
  const Result<Dataset> iris = ReadCsvDataset(dir + "/iris.csv");
  ASSERT_TRUE(iris.ok()) << iris.error();
  EXPECT_EQ(iris->size(), 150);
  EXPECT_EQ(iris->dim(), 4);
  EXPECT_EQ(iris->class_names.size(), 3u);
  const Result<Dataset> bc = ReadCsvDataset(dir + "/breast_cancer.csv");
  ASSERT_TRUE(bc.ok()) << bc.error();
  EXPECT_EQ(bc->dim(), 30);
}

TEST(kde_Dataset, HeaderlessNumericCsvTakesTheLastColumnAsLabel) {
  const std::string path = std::string(CURIO_TEST_OUTPUT_DIR) + "/headerless_good.csv";
  ASSERT_TRUE(WriteFileAtomically(path, "1.5,2,7\n0.5,1,3\n2.5,0,7\n").ok());
  const Result<Dataset> d = ReadCsvDataset(path);
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->format, "csv-headerless");
  EXPECT_EQ(d->size(), 3);
  EXPECT_EQ(d->dim(), 2);
  EXPECT_EQ(d->class_names, (std::vector<std::string>{"3", "7"}));
  EXPECT_EQ(d->y, (std::vector<int>{1, 0, 1}));
  EXPECT_DOUBLE_EQ(d->x[0](0), 1.5);
}

// scikit-learn's bundled digits (python3-sklearn): 1797 8x8 images, gzip-compressed headerless CSV.
const std::string kDigits = "/usr/lib/python3/dist-packages/sklearn/datasets/data/digits.csv.gz";

TEST(kde_Dataset, ReadsScikitLearnDigitsThroughZlib) {
  if (!std::filesystem::exists(kDigits))
    GTEST_SKIP() << "python3-sklearn's digits data absent: " << kDigits;
  const Result<Dataset> d = ReadCsvDataset(kDigits);
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_EQ(d->size(), 1797);
  EXPECT_EQ(d->dim(), 64);
  ASSERT_EQ(d->class_names.size(), 10u);
  EXPECT_EQ(d->class_names.front(), "0");
  EXPECT_EQ(d->class_names.back(), "9");
  // First image of the file: a zero whose first row of pixels is 0 0 5 13 9 1 0 0.
  EXPECT_EQ(d->y[0], 0);
  EXPECT_DOUBLE_EQ(d->x[0](2), 5.0);
  EXPECT_DOUBLE_EQ(d->x[0](3), 13.0);
}

TEST(kde_Dataset, TruncatedGzipIsRefusedWithThePath) {
  if (!std::filesystem::exists(kDigits))
    GTEST_SKIP() << "python3-sklearn's digits data absent: " << kDigits;
  const Result<std::string> all = ReadFile(kDigits);
  ASSERT_TRUE(all.ok());
  const std::string cut = std::string(CURIO_TEST_OUTPUT_DIR) + "/digits_truncated.csv.gz";
  ASSERT_TRUE(WriteFileAtomically(cut, all->substr(0, all->size() / 2)).ok());
  const Result<Dataset> d = ReadCsvDataset(cut);
  ASSERT_FALSE(d.ok());
  EXPECT_NE(d.error().ToString().find(cut + ": truncated gzip data"), std::string::npos)
      << d.error();
}

TEST(kde_Dataset, StratifiedSplitKeepsClassProportionsAndIsSeeded) {
  std::vector<int> y;
  for (int i = 0; i < 30; ++i) y.push_back(i < 10 ? 0 : 1);
  const Split a = StratifiedSplit(y, 0.5, 3), b = StratifiedSplit(y, 0.5, 3);
  EXPECT_EQ(a.test, b.test);
  int test0 = 0;
  for (int r : a.test) test0 += y[static_cast<std::size_t>(r)] == 0;
  EXPECT_EQ(test0, 5);
  EXPECT_EQ(a.test.size(), 15u);
}

}  // namespace
}  // namespace curio::kde

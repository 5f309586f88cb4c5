#include "formats/report_html.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "core/common/error.h"
#include "tests/browser_check.h"
#include "tests/test_support.h"

namespace unscatter {
namespace {

/// A w x h gradient, different per `seed`, so that the images are told apart.
RgbImage gradient(int w, int h, int seed) {
  RgbImage image;
  image.width = w;
  image.height = h;
  image.pixels.resize(size_t(w) * size_t(h) * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = &image.pixels[(size_t(y) * size_t(w) + size_t(x)) * 3];
      p[0] = uint8_t(x * 255 / (w - 1));
      p[1] = uint8_t(y * 255 / (h - 1));
      p[2] = uint8_t((seed * 80 + x + y) % 256);
    }
  return image;
}

/// Three renders side by side, one error map, the figures, three iterations and settings.
ReportPage sample_page() {
  ReportPage page;
  page.title = "unscatter report: Duck.glb (compensate)";
  page.figures = {
      {"mean CIEDE2000", "3.21"}, {"95th percentile CIEDE2000", "7.90"}, {"iterations", "3"}};
  page.images = {
      {"target", "the texture as designed", "previews/target.png", gradient(64, 64, 0)},
      {"direct", "shell colour over white", "previews/direct.png", gradient(64, 64, 1)},
      {"compensated", "after 3 iterations", "previews/compensated.png", gradient(64, 64, 2)},
      {"error", "CIEDE2000 per sample", "previews/error.png", gradient(48, 32, 3)}};
  page.image_groups = {"renders", "renders", "renders", "error maps"};
  page.iteration_mean_de2000 = {10, 8, 7.5};
  page.settings = {{"mode", "compensate"},
                   {"profile", "j750"},
                   {"seed", 1},
                   {"spp", 16},
                   {"size_mm", {20, 20, 20}}};
  return page;
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(ReportHtml, WritesPageAndImagesBesideIt) {
  testing::TempDir dir;
  const ReportPage page = sample_page();
  write_report_html(dir.path, page);

  ASSERT_TRUE(std::filesystem::is_regular_file(dir.path / "report.html"));
  for (const ReportImage& image : page.images) {
    const RgbImage back = read_png(dir.path / image.file);
    EXPECT_EQ(back.width, image.image.width) << image.file;
    EXPECT_EQ(back.height, image.image.height) << image.file;
    EXPECT_EQ(back.pixels, image.image.pixels) << image.file;
  }
  const std::string html = testing::read_file(dir.path / "report.html");
  EXPECT_EQ(html.find("http://"), std::string::npos) << "the page must work offline";
  EXPECT_EQ(html.find("https://"), std::string::npos) << "the page must work offline";
  EXPECT_EQ(count(html, "src=\"data:image/png;base64,iVBORw0KGgo"), 4u);  // the PNG signature
  EXPECT_NE(html.find("image-rendering: pixelated"), std::string::npos);
  EXPECT_NE(html.find("<td>3.21</td>"), std::string::npos);
  EXPECT_NE(html.find("<h3>renders</h3>"), std::string::npos);
  EXPECT_NE(html.find("<h3>error maps</h3>"), std::string::npos);
  EXPECT_NE(html.find("<polyline"), std::string::npos) << "three iterations make a chart";
  EXPECT_NE(html.find("<dt>profile</dt><dd>j750</dd>"), std::string::npos);
  // 64 px images are shown 6 times enlarged: whole texels, in the 256-512 px range.
  EXPECT_NE(html.find("width=\"384\" height=\"384\""), std::string::npos);
}

TEST(ReportHtml, EscapesEveryText) {
  testing::TempDir dir;
  ReportPage page = sample_page();
  page.title = "<script>document.body.dataset.injected = 1</script> & \"quoted\"";
  page.figures.push_back({"<b>bold</b>", "a < b"});
  page.settings["note"] = "</pre><img src=x>";
  write_report_html(dir.path, page);
  const std::string html = testing::read_file(dir.path / "report.html");
  EXPECT_EQ(html.find("<script>document"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;document.body.dataset.injected = 1&lt;/script&gt; &amp; "
                      "&quot;quoted&quot;"),
            std::string::npos);
  EXPECT_EQ(html.find("<b>bold</b>"), std::string::npos);
  EXPECT_NE(html.find("<td>a &lt; b</td>"), std::string::npos);
  EXPECT_EQ(html.find("<img src=x>"), std::string::npos);
  EXPECT_EQ(count(html, "<script>"), 1u) << "only the page's own script";
}

TEST(ReportHtml, RefusesImagesOutsideTheFolderOrEmpty) {
  testing::TempDir dir;
  ReportPage page = sample_page();
  page.images[1].file = "../escaped.png";
  try {
    write_report_html(dir.path, page);
    FAIL() << "expected OutputError";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("escaped.png"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir.path / "report.html"));

  page = sample_page();
  page.images[2].image = RgbImage{};
  try {
    write_report_html(dir.path, page);
    FAIL() << "expected OutputError";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("compensated.png"), std::string::npos) << e.what();
  }
}

TEST(ReportHtml, OpensInHeadlessChromiumWithAllImages) {
  if (!testing::chromium_available()) {
    if (std::getenv("CI") != nullptr)
      FAIL() << "chromium not found (CI is set; packaging/install-deps.sh installs it)";
    else
      GTEST_SKIP() << "chromium not found (packaging/install-deps.sh installs it); skipping";
  }
  testing::TempDir dir;
  ReportPage page = sample_page();
  page.title = "<script>document.body.dataset.injected = 1</script>";
  write_report_html(dir.path, page);

  const testing::BrowserPage loaded = testing::load_in_chromium(dir.path / "report.html");
  ASSERT_TRUE(loaded.ran) << loaded.error;
  EXPECT_EQ(loaded.images_loaded, "4/4") << "images that did not decode";
  EXPECT_NE(loaded.dom.find("3.21"), std::string::npos);
  for (const ReportFigure& figure : page.figures)
    EXPECT_NE(loaded.dom.find("<th scope=\"row\">" + figure.label + "</th>"), std::string::npos)
        << figure.label;
  EXPECT_EQ(loaded.dom.find("data-injected"), std::string::npos) << "the title ran as a script";
}

}  // namespace
}  // namespace unscatter

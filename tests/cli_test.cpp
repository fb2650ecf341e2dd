// The CLI as a user meets it: the documented outputs, and bad arguments that must fail with
// one clear line, a non-zero exit and no output files.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "luxfield/image/io.h"
#include "luxfield/util/fileio.h"

namespace fs = std::filesystem;

namespace {

struct Result {
  int status = -1;
  std::string out, err;
};

Result run(const std::string& args) {
  const fs::path errFile =
      fs::temp_directory_path() / ("luxfield_cli_err_" + std::to_string(::getpid()));
  const std::string cmd = std::string(LUXFIELD_BIN) + " " + args + " 2>" + errFile.string();
  Result r;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(errFile);
  std::stringstream s;
  s << e.rdbuf();
  r.err = s.str();
  fs::remove(errFile);
  return r;
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = fs::temp_directory_path() / ("luxfield_cli_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path dir;
};

// A diffuse screen 0.6 m away lit by the light field a.lf.exr beside the scene, seen by an
// orthographic camera of the given resolution (JSON text, e.g. "8, 8").
std::string screenScene(const std::string& resolution) {
  return R"({"camera": {"type": "orthographic", "eye": [0, 0, 0.3], "target": [0, 0, 1], "width": 0.3, "resolution": [)" +
         resolution + R"(]}, "materials": {"screen": {"type": "diffuse", "albedo": 0.8}},
    "shapes": [{"type": "quad", "corner": [-1, -1, 0.6], "edge1": [2, 0, 0], "edge2": [0, 2, 0], "material": "screen"}],
    "lights": [{"type": "lightfield", "file": "a.lf.exr"}]})";
}

void expectOneLineError(const Result& r, const std::string& mention) {
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find(mention), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace

TEST_F(Cli, BasisJsonHasTheDocumentedShape) {
  for (const std::string name : {"box", "hat", "bellq"}) {
    const Result r = run("basis " + name + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.size(), 3u);
    EXPECT_EQ(j["basis"], name);
    for (const char* part : {"primal", "dual"}) {
      const auto& x = j[part]["x"];
      const auto& y = j[part]["y"];
      ASSERT_EQ(j[part].size(), 2u);
      ASSERT_GE(x.size(), 2001u);
      ASSERT_EQ(x.size(), y.size());
      EXPECT_EQ(y.front().get<double>(), 0.0) << name << " " << part;
      EXPECT_EQ(y.back().get<double>(), 0.0) << name << " " << part;
      for (size_t i = 1; i < x.size(); ++i) ASSERT_LT(x[i - 1].get<double>(), x[i].get<double>());
    }
    // The samples cover the whole support: bellq's dual lives on [-2, 2], its primal on [-1, 1].
    if (name == "bellq") {
      EXPECT_LE(j["dual"]["x"].front().get<double>(), -2.0);
      EXPECT_GE(j["dual"]["x"].back().get<double>(), 2.0);
      EXPECT_LE(j["primal"]["x"].front().get<double>(), -1.0);
      EXPECT_GE(j["primal"]["x"].back().get<double>(), 1.0);
      double peak = 0;
      for (const auto& v : j["dual"]["y"]) peak = std::max(peak, v.get<double>());
      EXPECT_NEAR(peak, 1.4, 0.05);
    }
  }
}

TEST_F(Cli, BasisPlotWritesSvgAndPng) {
  ASSERT_EQ(run("basis bellq --plot " + (dir / "b.svg").string()).status, 0);
  ASSERT_EQ(run("basis bellq --plot " + (dir / "b.png").string()).status, 0);
  EXPECT_GT(fs::file_size(dir / "b.svg"), 1000u);
  EXPECT_GT(fs::file_size(dir / "b.png"), 1000u);
}

TEST_F(Cli, FiltersWritesTheSlidesAndJson) {
  const Result r =
      run("filters --basis bellq --dual-width 30mm --dpi 1016 --out " + (dir / "f").string());
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"dual_positive.png", "dual_negative.png", "filters.json"})
    EXPECT_TRUE(fs::exists(dir / "f" / f)) << f;
  std::ifstream in(dir / "f" / "filters.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["pixels"], 1200);
  EXPECT_GT(j["slides"]["negative"]["scale"].get<double>(), 0);
}

TEST_F(Cli, BadArgumentsFailCleanlyAndWriteNothing) {
  const std::string out = " --out " + (dir / "f").string();
  expectOneLineError(run("filters --basis nope" + out), "nope");
  expectOneLineError(run("filters --dual-width -30mm" + out), "--dual-width");
  expectOneLineError(run("filters --dual-width 30" + out), "unit");
  expectOneLineError(run("filters --dpi 0" + out), "--dpi");
  EXPECT_FALSE(fs::exists(dir / "f"));
  std::ofstream(dir / "file") << "x";
  expectOneLineError(run("filters --out " + (dir / "file" / "sub").string()), "file");
  expectOneLineError(run("basis gauss --json"), "gauss");
  expectOneLineError(run("basis bellq --dual-criterion prettiest"), "prettiest");
  expectOneLineError(run("basis bellq --plot " + (dir / "p.jpg").string()), "p.jpg");
  EXPECT_NE(run("frobnicate").status, 0);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()),
            1);  // only "file"
}

TEST_F(Cli, QuietPrintsNothing) {
  const Result r = run("--quiet filters --out " + (dir / "q").string());
  ASSERT_EQ(r.status, 0);
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(r.err, "");
}

TEST_F(Cli, SynthInfoProjectPipeline) {
  const std::string lf = (dir / "beam.lf.exr").string();
  ASSERT_EQ(run("synth --views 5x5 --window 24x24 --out " + lf).status, 0);
  // --window as the window's size on M: whole pixels of --pitch (0.25 mm) only.
  const std::string lf6 = (dir / "mm.lf.exr").string();
  ASSERT_EQ(run("synth --views 5x5 --window 6mmx6mm --out " + lf6).status, 0);
  EXPECT_EQ(nlohmann::json::parse(run("info " + lf6 + " --json --rays 0").out)["summary"]["window"],
            nlohmann::json::array({24, 24}));
  expectOneLineError(
      run("synth --views 5x5 --window 6.1mmx6mm --out " + (dir / "no.lf.exr").string()),
      "--window");
  EXPECT_FALSE(fs::exists(dir / "no.lf.exr"));
  const Result info = run("info " + lf + " --json");
  ASSERT_EQ(info.status, 0) << info.err;
  const nlohmann::json j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["summary"]["views"], nlohmann::json::array({5, 5}));
  EXPECT_EQ(j["summary"]["window"], nlohmann::json::array({24, 24}));
  EXPECT_DOUBLE_EQ(j["summary"]["zS"].get<double>(), 0.02);
  EXPECT_DOUBLE_EQ(j["summary"]["d"].get<double>(), 0.035);
  EXPECT_EQ(j["summary"]["basis"], "bellq");
  EXPECT_EQ(j["summary"]["prefilter"], "dual");
  EXPECT_EQ(j["summary"]["memoryBytes"], 5 * 5 * 24 * 24 * 12);
  EXPECT_GT(j["summary"]["totalFlux"][0].get<double>(), 0);
  const Result rgbe = run("info " + lf + " --json --storage rgbe");
  EXPECT_EQ(nlohmann::json::parse(rgbe.out)["summary"]["memoryBytes"], 5 * 5 * 24 * 24 * 4);
  EXPECT_EQ(run("info " + lf).status, 0);
  for (const char* ext : {"exr", "pfm", "png"}) {
    const std::string out = (dir / (std::string("p.") + ext)).string();
    const Result p =
        run("project " + lf + " --distance 750mm --size 0.2mx0.1m --res 32x16 --out " + out);
    ASSERT_EQ(p.status, 0) << p.err;
    EXPECT_TRUE(fs::exists(out));
  }
  EXPECT_EQ(
      run("project " + lf + " --method approx --distance 300mm --size 0.1mx0.1m --res 8x8 --out " +
          (dir / "a.exr").string())
          .status,
      0);
}

TEST_F(Cli, LightFieldCommandsRejectBadInput) {
  const std::string lf = (dir / "beam.lf.exr").string();
  ASSERT_EQ(run("synth --views 3x3 --window 12x12 --out " + lf).status, 0);
  expectOneLineError(run("synth --spacing 1mm --pitch 0.3mm --out " + (dir / "x.exr").string()),
                     "not an integer");
  expectOneLineError(run("info " + (dir / "nope.exr").string()), "nope.exr");
  std::ofstream(dir / "junk.exr") << "junk";
  expectOneLineError(run("info " + (dir / "junk.exr").string()), "junk.exr");
  const std::string out = " --out " + (dir / "p.exr").string();
  expectOneLineError(run("project " + lf + " --distance 20mm" + out), "sampling plane");
  expectOneLineError(run("project " + lf + " --distance 1" + out), "unit");
  expectOneLineError(run("project " + lf + " --method fancy" + out), "fancy");
  expectOneLineError(run("project " + lf + " --res 0x10" + out), "--res");
  expectOneLineError(run("project " + lf + " --out " + (dir / "p.tif").string()), "p.tif");
  EXPECT_FALSE(fs::exists(dir / "p.exr"));
  EXPECT_FALSE(fs::exists(dir / "x.exr"));
}

TEST_F(Cli, LuminairesAreListed) {
  const Result r = run("luminaires --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 4u);
  EXPECT_EQ(j[0]["name"], "slide-projector");
  EXPECT_DOUBLE_EQ(j[0]["parameters"]["focal-length"].get<double>(), 0.059);
  EXPECT_GT(j[1]["totalFlux"][1].get<double>(), 0);
  // One key style (the CLI's --param names), lengths with their unit, the derived values apart.
  for (const nlohmann::json& l : j)
    for (auto it = l["parameters"].begin(); it != l["parameters"].end(); ++it)
      EXPECT_EQ(it.key(), [&] {
        std::string k = it.key();
        for (char& c : k) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        return k;
      }()) << it.key();
  const Result text = run("luminaires");
  ASSERT_EQ(text.status, 0) << text.err;
  EXPECT_NE(text.out.find("focal-length 59 mm"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("derived:    slide-distance 62.7 mm"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("filament-radius 400 um"), std::string::npos) << text.out;
}

TEST_F(Cli, GroundTruthProjectionOfLuminaireModels) {
  const std::string out = (dir / "gt.exr").string();
  const Result r =
      run("project --luminaire slide-projector --focus 1m --distance 1m --size 0.6mx0.4m "
          "--res 24x16 --out " +
          out);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("estimated relative RMSE"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out));
  EXPECT_EQ(run("project --luminaire bike-light --ground-truth backward --max-samples 256 "
                "--distance 750mm "
                "--size 1mx1m --res 8x8 --out " +
                (dir / "b.pfm").string())
                .status,
            0);
  expectOneLineError(run("project --luminaire lantern --distance 1m --out " + out), "lantern");
  expectOneLineError(
      run("project --luminaire maglite --param colour=red --distance 1m --out " + out), "colour");
  expectOneLineError(
      run("project --luminaire maglite --focus-offset 30mm --distance 1m --out " + out),
      "filament");
  expectOneLineError(run("project --luminaire maglite --distance 0m --out " + out), "--distance");
  expectOneLineError(
      run("project --luminaire maglite --ground-truth sideways --distance 1m --out " + out),
      "sideways");
  expectOneLineError(run("project " + out + " --luminaire maglite --distance 1m --out " + out),
                     "either");
}

TEST_F(Cli, SimulateAndCompare) {
  const std::string lf = (dir / "sim.lf.exr").string();
  const Result r =
      run("simulate --luminaire maglite --setup A --views 3x3 --dual-width 8mm --gap 10mm "
          "--sensor-distance 30mm --sensor 10mmx10mm --sensor-res 20x20 --max-samples 64 --out " +
          lf);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("sampling error"), std::string::npos) << r.out;
  const nlohmann::json j = nlohmann::json::parse(run("info " + lf + " --json").out);
  EXPECT_EQ(j["summary"]["views"], nlohmann::json::array({3, 3}));
  EXPECT_EQ(j["provenance"]["luminaire"], "maglite");
  EXPECT_EQ(j["provenance"]["simulator"]["setup"], "A");
  // Setup B, pinhole prefilter, snapped pitch and noise.
  const Result b = run(
      "simulate --luminaire maglite --setup B --views 3x3 --dual-width 8mm --screen-distance 100mm "
      "--screen 30mmx30mm --screen-res 16x16 --snap-pitch --prefilter pinhole --basis hat --noise "
      "--median "
      "--max-samples 16 --out " +
      (dir / "b.lf.exr").string());
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_NE(b.out.find("--snap-pitch"), std::string::npos) << b.out;
  // compare: an image against itself, and against another.
  const std::string p1 = (dir / "p1.exr").string(), p2 = (dir / "p2.exr").string();
  ASSERT_EQ(
      run("project " + lf + " --distance 200mm --size 0.2mx0.2m --res 16x16 --out " + p1).status,
      0);
  ASSERT_EQ(
      run("project " + lf + " --distance 210mm --size 0.2mx0.2m --res 16x16 --out " + p2).status,
      0);
  const nlohmann::json same =
      nlohmann::json::parse(run("compare " + p1 + " " + p1 + " --json").out);
  EXPECT_EQ(same["relativeRmse"], 0.0);
  EXPECT_EQ(same["maxError"], 0.0);
  const nlohmann::json diff =
      nlohmann::json::parse(run("compare " + p1 + " " + p2 + " --json").out);
  EXPECT_GT(diff["relativeRmse"].get<double>(), 0);
  EXPECT_TRUE(diff["psnr"].is_number());
  // --beam: only the box where B is brighter than the share of its peak; the box is reported.
  const nlohmann::json beam =
      nlohmann::json::parse(run("compare " + p1 + " " + p2 + " --json --beam 0.5").out);
  ASSERT_TRUE(beam.contains("beam")) << beam.dump();
  const auto box = beam["beam"]["box"];
  EXPECT_LT(box[2].get<int>() - box[0].get<int>(), 16);
  EXPECT_GT(beam["beam"]["luminanceOutside"].get<double>(), 0);
  EXPECT_NE(beam["relativeRmse"].get<double>(), diff["relativeRmse"].get<double>());
  expectOneLineError(run("compare " + p1 + " " + p2 + " --beam 2"), "--beam");
}

TEST_F(Cli, SimulateRejectsBadInput) {
  const std::string out = " --out " + (dir / "x.exr").string();
  expectOneLineError(run("simulate --luminaire maglite --setup C" + out), "--setup");
  expectOneLineError(run("simulate --luminaire maglite --prefilter lens" + out), "lens");
  expectOneLineError(run("simulate --luminaire maglite --sensor-res 151x100" + out),
                     "not an integer");
  expectOneLineError(run("simulate --setup A" + out), "--luminaire");
  expectOneLineError(run("simulate --luminaire maglite --median" + out), "--median");
  expectOneLineError(
      run("compare " + (dir / "nope.exr").string() + " " + (dir / "nope2.exr").string()),
      "nope.exr");
  EXPECT_FALSE(fs::exists(dir / "x.exr"));
}

// A capture with a black level and a reference photographed by the same camera; the
// gain calibrated into a new capture folder that process reads; every mistake one line.
TEST_F(Cli, CalibrateTheGainFromAReference) {
  const std::string cap = (dir / "cap").string(), ref = (dir / "ref").string(),
                    cal = (dir / "cal").string();
  const std::string sim =
      "simulate --luminaire maglite --setup A --views 3x3 --dual-width 8mm --sensor 12mmx12mm "
      "--sensor-res 12x12 --max-samples 32 --camera-res 24x24 --capture-oversample 1 ";
  expectOneLineError(run(sim + "--write-capture " + cap + " --write-reference " + ref +
                         " --reference-irradiance 2lx"),
                     "--reference-irradiance");
  expectOneLineError(run(sim + "--write-capture " + cap + " --black-level 300"), "--black-level");
  // The camera's options without the capture they describe: an error, not ignored.
  expectOneLineError(run(sim + "--out " + (dir / "x.lf.exr").string() + " --black-level 12"),
                     "--write-capture");
  expectOneLineError(run(sim + "--write-capture " + cap + " --reference-irradiance 0.002W/m^2"),
                     "--write-reference");
  EXPECT_FALSE(fs::exists(dir / "x.lf.exr"));
  EXPECT_FALSE(fs::exists(dir / "cap"));
  // Too bright for the camera's fastest shutter: said before anything is written.
  expectOneLineError(run(sim + "--write-capture " + cap + " --write-reference " + ref +
                         " --reference-irradiance 1e9W/m^2"),
                     "1/8000 s");
  EXPECT_FALSE(fs::exists(dir / "ref" / "reference.json"));
  const Result w = run(sim + "--black-level 12 --write-capture " + cap + " --write-reference " +
                       ref + " --reference-irradiance 0.002W/m^2");
  ASSERT_EQ(w.status, 0) << w.err;
  EXPECT_TRUE(fs::exists(dir / "ref" / "reference.json"));
  const nlohmann::json original =
      nlohmann::json::parse(luxfield::readTextFile(dir / "cap" / "capture.json"));
  EXPECT_EQ(original["camera"]["blackLevel"], 12);
  const nlohmann::json rj =
      nlohmann::json::parse(luxfield::readTextFile(dir / "ref" / "reference.json"));
  EXPECT_EQ(rj["irradiance"], 0.002);
  const Result c = run("calibrate " + cap + " --reference " + ref + " --out " + cal + " --json");
  ASSERT_EQ(c.status, 0) << c.err;
  const nlohmann::json cj = nlohmann::json::parse(c.out);
  EXPECT_NEAR(cj["gain"].get<double>() / original["simulated"]["gain"].get<double>(), 1, 0.01);
  EXPECT_TRUE(fs::exists(dir / "cal" / "response.json"));
  EXPECT_EQ(luxfield::readTextFile(dir / "cap" / "capture.json"),
            original.dump(1) + "\n");  // only read
  // The new folder is a capture folder: check and process read it, with its curve.
  EXPECT_EQ(run("check " + cal).status, 0);
  const Result p = run("process " + cal + " --out " + (dir / "cal.lf.exr").string() + " --json");
  ASSERT_EQ(p.status, 0) << p.err;
  EXPECT_NE(p.out.find("camera.responseCurve"), std::string::npos) << p.out;
  // Mistakes: an existing output, a missing reference, a reference of the other setup.
  expectOneLineError(run("calibrate " + cap + " --reference " + ref + " --out " + cal),
                     "not an empty folder");
  expectOneLineError(run("calibrate " + cap + " --reference " + ref + " --out " + cap),
                     "is inside the capture folder");
  expectOneLineError(run("calibrate " + cap + " --reference " + ref + " --out " + cap + "/sub"),
                     "is inside the capture folder");
  expectOneLineError(run("calibrate " + cap + " --reference " + (dir / "nope").string() +
                         " --out " + (dir / "x").string()),
                     "nope");
  nlohmann::json other = rj;
  other["setup"] = "B";
  luxfield::writeTextFileAtomic(dir / "ref" / "other.json", other.dump());
  expectOneLineError(run("calibrate " + cap + " --reference " +
                         (dir / "ref" / "other.json").string() + " --out " + (dir / "x").string()),
                     "other.json: setup");
  EXPECT_FALSE(fs::exists(dir / "x"));
}

TEST_F(Cli, WriteCaptureThenProcess) {
  const std::string cap = (dir / "cap").string(), lf = (dir / "p.lf.exr").string();
  const std::string sim =
      "simulate --luminaire maglite --setup B --views 3x3 --dual-width 8mm --screen-distance 100mm "
      "--screen 24mmx24mm --screen-res 12x12 --max-samples 32 --camera-res 120x120 "
      "--capture-oversample 1 ";
  const Result w = run(sim + "--write-capture " + cap);
  ASSERT_EQ(w.status, 0) << w.err;
  EXPECT_NE(w.out.find("54 images"), std::string::npos) << w.out;
  EXPECT_TRUE(fs::exists(dir / "cap" / "capture.json"));
  EXPECT_TRUE(fs::exists(dir / "cap" / "calibration.png"));
  // The folder is never overwritten.
  expectOneLineError(run(sim + "--write-capture " + cap), "not an empty folder");
  // Check it first: ok, the slides' scale factors those of the print, the pictures.
  const std::string sheets = (dir / "sheets").string();
  const Result c = run("check " + cap + " --out " + sheets);
  ASSERT_EQ(c.status, 0) << c.err << c.out;
  EXPECT_NE(c.out.find("ok: 0 errors, 0 warnings"), std::string::npos) << c.out;
  EXPECT_EQ(luxfield::readImageHeader(dir / "sheets" / "contact_sheet.png").width, 3 * 98);
  EXPECT_TRUE(fs::exists(dir / "sheets" / "coverage.png"));
  const nlohmann::json cj = nlohmann::json::parse(run("check " + cap + " --json").out);
  EXPECT_EQ(cj["ok"], true);
  EXPECT_EQ(cj["images"], 54);
  EXPECT_EQ(cj["shots"].size(), 18u);
  EXPECT_NEAR(cj["slides"]["scalePositive"].get<double>(),
              cj["slides"]["expectedScalePositive"].get<double>(), 1e-4);
  // Scale factors of another print (docs/CAPTURE.md's old example): refused by check and process.
  {
    const std::string wrong = (dir / "wrong").string();
    fs::copy(cap, wrong, fs::copy_options::recursive);
    nlohmann::json j =
        nlohmann::json::parse(luxfield::readTextFile(fs::path(wrong) / "capture.json"));
    j["slides"]["scalePositive"] = 1.6507;
    j["slides"]["scaleNegative"] = 0.6507;
    luxfield::writeTextFileAtomic(fs::path(wrong) / "capture.json", j.dump(1));
    const Result bad = run("check " + wrong);
    EXPECT_EQ(bad.status, 1);
    EXPECT_NE(bad.out.find("slides.scalePositive: 1.6507 does not belong to the bellq dual"),
              std::string::npos)
        << bad.out;
    expectOneLineError(run("process " + wrong + " --out " + (dir / "w.lf.exr").string()),
                       "slides.scalePositive");
    expectOneLineError(
        run("process " + wrong + " --accept-warnings --out " + (dir / "w.lf.exr").string()),
        "slides.scalePositive");
    EXPECT_FALSE(fs::exists(dir / "w.lf.exr"));
  }
  const Result p = run("process " + cap + " --out " + lf + " --json");
  ASSERT_EQ(p.status, 0) << p.err;
  const nlohmann::json j = nlohmann::json::parse(p.out);
  EXPECT_EQ(j["views"], 9);
  EXPECT_EQ(j["images"], 54);
  EXPECT_EQ(j["response"], "debevec");
  const nlohmann::json info = nlohmann::json::parse(run("info " + lf + " --json").out);
  EXPECT_EQ(info["summary"]["views"], nlohmann::json::array({3, 3}));
  // A run stopped on purpose (or interrupted) keeps its views beside the output and is
  // finished by --resume into the same file, byte for byte; the capture is never written.
  {
    const std::string r = (dir / "r.lf.exr").string();
    expectOneLineError(run("process " + cap + " --stop-after 7 --out " + r), "--resume");
    EXPECT_TRUE(fs::exists(r + ".work"));
    EXPECT_FALSE(fs::exists(r));
    expectOneLineError(run("process " + cap + " --out " + r),
                       "holds");  // nothing thrown away by accident
    std::ofstream(r + ".work/notes.txt")
        << "a user's file";  // removing the finished folder keeps it
    const Result resumed = run("process " + cap + " --resume --json --out " + r);
    ASSERT_EQ(resumed.status, 0) << resumed.err;
    EXPECT_GE(nlohmann::json::parse(resumed.out)["resumed"].get<int>(), 7);
    EXPECT_TRUE(fs::exists(r + ".work/notes.txt"));
    EXPECT_EQ(std::distance(fs::directory_iterator(r + ".work"), fs::directory_iterator()), 1);
    fs::remove_all(r + ".work");
    // A run refused before any work (a half-pixel window shift) leaves no work folder behind, so
    // the corrected command needs no --resume.
    const std::string h = (dir / "h.lf.exr").string();
    expectOneLineError(run("process " + cap + " --resolution 7x7 --out " + h), "not an integer");
    EXPECT_FALSE(fs::exists(h + ".work"));
    auto bytes = [](const std::string& f) {
      std::ifstream in(f, std::ios::binary);
      return std::string(std::istreambuf_iterator<char>(in), {});
    };
    EXPECT_TRUE(bytes(r) == bytes(lf));
  }
  EXPECT_EQ(info["provenance"]["simulated"]["luminaire"], "maglite");
  // Bad folders: one line naming the file, and no output.
  const std::string bad = (dir / "bad.lf.exr").string();
  expectOneLineError(run("process " + (dir / "nope").string() + " --out " + bad), "nope");
  expectOneLineError(run("process " + cap + " --out " + bad + " --response magic"), "magic");
  fs::remove(dir / "cap" / "views" / "v01_01_negative_2.png");
  expectOneLineError(run("process " + cap + " --out " + bad), "v01_01_negative_2.png");
  EXPECT_FALSE(fs::exists(bad));
}

TEST_F(Cli, DemoNeverReplacesAFolderItDidNotWrite) {
  fs::create_directories(dir / "out" / "capture");
  std::ofstream(dir / "out" / "capture" / "mine.txt") << "a user's file";
  expectOneLineError(run("demo --quick --out " + (dir / "out").string()),
                     "not a capture the demo wrote");
  EXPECT_TRUE(fs::exists(dir / "out" / "capture" / "mine.txt"));
  EXPECT_FALSE(fs::exists(dir / "out" / "report.html"));
}

TEST_F(Cli, RaysIesAndTheirInfo) {
  const std::string lf = (dir / "beam.lf.exr").string();
  ASSERT_EQ(run("synth --views 5x5 --window 24x24 --spread 0.2 --out " + lf).status, 0);
  // The table is built and saved beside the light field, then loaded.
  const Result built = run("sampler " + lf);
  ASSERT_EQ(built.status, 0) << built.err;
  EXPECT_NE(built.out.find("built"), std::string::npos) << built.out;
  EXPECT_TRUE(fs::exists(lf + ".sampler"));
  EXPECT_NE(run("sampler " + lf).out.find("loaded"), std::string::npos);
  const std::string rays = (dir / "beam.tm25").string();
  const Result r = run("rays " + lf + " --count 5000 --seed 2 --out " + rays);
  ASSERT_EQ(r.status, 0) << r.err;
  const Result ri = run("info " + rays + " --json");
  ASSERT_EQ(ri.status, 0) << ri.err;
  const nlohmann::json j = nlohmann::json::parse(ri.out);
  EXPECT_EQ(j["rays"], 5000);
  EXPECT_EQ(j["format"], "IES TM-25-13");
  const Result lfInfo = run("info " + lf + " --json");
  const nlohmann::json lfJson = nlohmann::json::parse(lfInfo.out);
  const double flux = lfJson["summary"]["totalFlux"][0].get<double>();
  EXPECT_NEAR(j["fluxOfRays"].get<double>(), flux, 1e-5 * flux);
  // The photometric summaries: the light field's is its own far field (ies), the ray file's its
  // rays' (5000 rays: 5-degree bins, the widest).
  const Result lfIes = run("ies " + lf + " --rays 2000000 --out " + (dir / "own.ies").string());
  ASSERT_EQ(lfIes.status, 0) << lfIes.err;
  const nlohmann::json own = nlohmann::json::parse(
      run("info " + (dir / "own.ies").string() + " --json").out)["photometry"];
  const nlohmann::json& lfPh = lfJson["photometry"];
  const nlohmann::json& rayPh = j["photometry"];
  EXPECT_NEAR(lfPh["flux"].get<double>(), own["flux"].get<double>(),
              1e-3 * own["flux"].get<double>());
  EXPECT_NEAR(lfPh["beamAngle"]["C0-C180"].get<double>(), own["beamAngle"]["C0-C180"].get<double>(),
              1.0);
  EXPECT_EQ(rayPh["binDegrees"], 5);
  // The rays carry watts (the mean of R, G and B): 683 lm/W, summed from the rays.
  EXPECT_NEAR(rayPh["flux"].get<double>(), 683 * j["fluxOfRays"].get<double>(),
              1e-6 * rayPh["flux"].get<double>());
  EXPECT_EQ(nlohmann::json::parse(run("info " + lf + " --json --rays 0").out).count("photometry"),
            0u);
  // The same seed gives the same bytes.
  const std::string again = (dir / "again.tm25").string();
  ASSERT_EQ(run("--quiet rays " + lf + " --count 5000 --seed 2 --out " + again).status, 0);
  std::ifstream a(rays, std::ios::binary), b(again, std::ios::binary);
  std::string sa((std::istreambuf_iterator<char>(a)), {}),
      sb((std::istreambuf_iterator<char>(b)), {});
  ASSERT_EQ(sa.size(), sb.size());
  EXPECT_EQ(sa.substr(0, 28) + sa.substr(56),
            sb.substr(0, 28) + sb.substr(56));  // all but the date (bytes 28-55)
  const std::string ies = (dir / "beam.ies").string();
  const Result ri2 =
      run("ies " + lf + " --resolution 1deg --rays 400000 --luminous-flux 250lm --out " + ies);
  ASSERT_EQ(ri2.status, 0) << ri2.err;
  const Result ii = run("info " + ies + " --json");
  ASSERT_EQ(ii.status, 0) << ii.err;
  const nlohmann::json k = nlohmann::json::parse(ii.out);
  EXPECT_NEAR(k["zonalLumens"].get<double>(), 250, 2.5);
  EXPECT_EQ(k["type"], "C");
  // The far field projects like any source.
  ASSERT_EQ(run("project " + ies + " --distance 1m --size 0.5mx0.5m --res 16x16 --out " +
                (dir / "ies.exr").string())
                .status,
            0);
  EXPECT_TRUE(fs::exists(dir / "ies.exr"));
}

TEST_F(Cli, RaysAndIesRejectBadInput) {
  const std::string lf = (dir / "beam.lf.exr").string();
  ASSERT_EQ(run("synth --views 3x3 --window 12x12 --out " + lf).status, 0);
  expectOneLineError(run("rays " + lf + " --count 10 --out " + (dir / "r.txt").string()), "r.txt");
  expectOneLineError(run("rays " + lf + " --count 0 --out " + (dir / "r.tm25").string()),
                     "--count");
  expectOneLineError(run("rays " + lf + " --lookup fast --out " + (dir / "r.tm25").string()),
                     "fast");
  expectOneLineError(run("rays " + lf + " --layout rows --out " + (dir / "r.tm25").string()),
                     "--layout: unknown table layout 'rows'");
  expectOneLineError(run("rays " + lf + " --storage int8 --out " + (dir / "r.tm25").string()),
                     "--storage: unknown storage 'int8'");
  expectOneLineError(run("ies " + lf + " --resolution 7deg --out " + (dir / "l.ies").string()),
                     "divide 90");
  expectOneLineError(run("ies " + lf + " --resolution 1 --out " + (dir / "l.ies").string()),
                     "unit");
  expectOneLineError(run("ies " + lf + " --luminous-flux 250W --out " + (dir / "l.ies").string()),
                     "lm");
  std::ofstream(dir / "bad.tm25") << "TM25 not really";
  expectOneLineError(run("info " + (dir / "bad.tm25").string()), "bad.tm25");
  std::ofstream(dir / "bad.ies") << "IESNA:LM-63-2002\n[TEST] x\n";
  expectOneLineError(run("info " + (dir / "bad.ies").string()), "bad.ies");
  // A damaged cached table is an error naming it, and the light field is untouched.
  std::ofstream(lf + ".sampler") << "junk";
  expectOneLineError(run("rays " + lf + " --count 10 --out " + (dir / "r.tm25").string()),
                     ".sampler");
  EXPECT_FALSE(fs::exists(dir / "r.tm25"));
  EXPECT_FALSE(fs::exists(dir / "l.ies"));
}

TEST_F(Cli, RenderWritesExrAndPngAndRejectsBadScenes) {
  const std::string lf = (dir / "beam.lf.exr").string();
  ASSERT_EQ(run("synth --views 5x5 --window 24x24 --spread 0.2 --out " + lf).status, 0);
  std::ofstream(dir / "screen.json") << R"({
    "camera": {"type": "orthographic", "eye": [0, 0, 0.3], "target": [0, 0, 1], "width": 0.3, "resolution": [16, 16]},
    "materials": {"screen": {"type": "diffuse", "albedo": 0.8}},
    "shapes": [{"type": "quad", "corner": [-1, -1, 0.6], "edge1": [2, 0, 0], "edge2": [0, 2, 0], "material": "screen"}],
    "lights": [{"type": "lightfield", "file": "beam.lf.exr"}]
  })";
  const std::string out = (dir / "img.exr").string();
  const Result r = run("render " + (dir / "screen.json").string() +
                       " --integrator path --spp 4 --seed 2 --out " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(out));
  EXPECT_TRUE(fs::exists(dir / "img.png"));
  std::ofstream(dir / "bad.json")
      << R"({"camera": {"eye": [0, 0, 0], "target": [0, 0, 1]}, "shapes": [], "lights": []})";
  expectOneLineError(
      run("render " + (dir / "bad.json").string() + " --out " + (dir / "b.exr").string()),
      "bad.json: shapes");
  expectOneLineError(
      run("render " + (dir / "nope.json").string() + " --out " + (dir / "b.exr").string()),
      "nope.json");
  expectOneLineError(run("render " + (dir / "screen.json").string() +
                         " --integrator photon --out " + (dir / "b.exr").string()),
                     "photon");
  expectOneLineError(
      run("render " + (dir / "screen.json").string() + " --out " + (dir / "b.png").string()),
      "b.png");
  // Final gathering's points: where they come from reaches the image; a share beyond [0, 1] is
  // refused.
  std::ofstream(dir / "room.json") << R"({
    "camera": {"type": "orthographic", "eye": [0, 0, 0.3], "target": [0, 0, 1], "width": 0.3, "resolution": [16, 16]},
    "materials": {"screen": {"type": "diffuse", "albedo": 0.8}},
    "shapes": [{"type": "quad", "corner": [-1, -1, 0.6], "edge1": [2, 0, 0], "edge2": [0, 2, 0], "material": "screen"},
               {"type": "quad", "corner": [0.2, -1, 0.3], "edge1": [0, 0, 0.7], "edge2": [0, 2, 0], "material": "screen"}],
    "lights": [{"type": "lightfield", "file": "beam.lf.exr"}]
  })";
  const std::string pm =
      "render " + (dir / "room.json").string() +
      " --integrator photonmap --photons 20000 --spp 1 --gather 4 --irradiance-points 50 --out ";
  ASSERT_EQ(run(pm + (dir / "g0.exr").string() + " --irradiance-global-share 0").status, 0);
  ASSERT_EQ(run(pm + (dir / "g1.exr").string() + " --irradiance-global-share 1").status, 0);
  EXPECT_NE(luxfield::readExr(dir / "g0.exr").data(), luxfield::readExr(dir / "g1.exr").data());
  expectOneLineError(run(pm + (dir / "b.exr").string() + " --irradiance-global-share 1.5"),
                     "--irradiance-global-share");
  // The density kernel reaches the image (the default is epanechnikov); an unknown one is named.
  ASSERT_EQ(
      run(pm + (dir / "ke.exr").string() + " --irradiance-global-share 1 --kernel box").status, 0);
  EXPECT_NE(luxfield::readExr(dir / "ke.exr").data(), luxfield::readExr(dir / "g1.exr").data());
  expectOneLineError(run(pm + (dir / "b.exr").string() + " --kernel gauss"),
                     "--kernel: unknown kernel 'gauss'");
  // The direct map's radius reaches the image; a length needs its unit.
  ASSERT_EQ(run(pm + (dir / "dr.exr").string() +
                " --irradiance-global-share 1 --direct map --direct-radius 1mm")
                .status,
            0);
  ASSERT_EQ(
      run(pm + (dir / "dw.exr").string() + " --irradiance-global-share 1 --direct map").status, 0);
  EXPECT_NE(luxfield::readExr(dir / "dr.exr").data(), luxfield::readExr(dir / "dw.exr").data());
  expectOneLineError(run(pm + (dir / "b.exr").string() + " --direct-radius 5"), "--direct-radius");
  // The photon numbers reach the image, the same for the same seed (the defaults: quasi-random
  // photons with the epanechnikov kernel; the paper's: random with the box); an unknown kind is
  // named.
  ASSERT_EQ(
      run(pm + (dir / "q1.exr").string() + " --irradiance-global-share 1 --photon-numbers random")
          .status,
      0);
  ASSERT_EQ(
      run(pm + (dir / "q2.exr").string() + " --irradiance-global-share 1 --photon-numbers random")
          .status,
      0);
  EXPECT_EQ(luxfield::readExr(dir / "q1.exr").data(), luxfield::readExr(dir / "q2.exr").data());
  EXPECT_NE(luxfield::readExr(dir / "q1.exr").data(), luxfield::readExr(dir / "g1.exr").data());
  ASSERT_EQ(run(pm + (dir / "qe.exr").string() +
                " --irradiance-global-share 1 --photon-numbers quasi-random --kernel epanechnikov")
                .status,
            0);
  EXPECT_EQ(luxfield::readExr(dir / "qe.exr").data(), luxfield::readExr(dir / "g1.exr").data());
  expectOneLineError(run(pm + (dir / "b.exr").string() + " --photon-numbers sobol"),
                     "--photon-numbers: unknown photon numbers 'sobol'");
  EXPECT_FALSE(fs::exists(dir / "b.exr"));
  EXPECT_FALSE(fs::exists(dir / "b.png"));
}

// render --far-field, --seeds and --tone.
TEST_F(Cli, RenderFarFieldSeedsAndToneCurve) {
  const std::string lf = (dir / "beam.lf.exr").string();
  ASSERT_EQ(run("synth --views 5x5 --window 24x24 --spread 0.2 --out " + lf).status, 0);
  std::ofstream(dir / "screen.json") << R"({
    "camera": {"type": "orthographic", "eye": [0, 0, 0.025], "target": [0, 0, 1], "width": 0.04, "resolution": [16, 16]},
    "materials": {"screen": {"type": "diffuse", "albedo": 0.8}},
    "shapes": [{"type": "quad", "corner": [-1, -1, 0.03], "edge1": [2, 0, 0], "edge2": [0, 2, 0], "material": "screen"}],
    "lights": [{"type": "lightfield", "file": "beam.lf.exr"}]
  })";
  const std::string base = "render " + (dir / "screen.json").string() + " --spp 16 --out ";
  Result r = run(base + (dir / "near.exr").string() + " --seeds 2");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("noise (2 seeds"), std::string::npos) << r.out;
  r = run(base + (dir / "far.exr").string() + " --far-field");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("far field: 1 measured light replaced"), std::string::npos) << r.out;
  // 1 cm beyond S (zS = 20 mm) the light field's extent shows: the point at its centre lights the
  // screen otherwise.
  const auto nearImg = luxfield::readExr(dir / "near.exr"),
             farImg = luxfield::readExr(dir / "far.exr");
  double num = 0, den = 0;
  for (size_t i = 0; i < nearImg.data().size(); ++i) {
    num += (farImg.data()[i] - nearImg.data()[i]) * (farImg.data()[i] - nearImg.data()[i]);
    den += nearImg.data()[i] * nearImg.data()[i];
  }
  EXPECT_GT(std::sqrt(num / den), 0.1);
  // A scene without a measured light has nothing to replace.
  std::ofstream(dir / "point.json") << R"({
    "camera": {"type": "orthographic", "eye": [0, 0, 0.3], "target": [0, 0, 1], "width": 0.3, "resolution": [8, 8]},
    "materials": {"screen": {"type": "diffuse", "albedo": 0.8}},
    "shapes": [{"type": "quad", "corner": [-1, -1, 0.6], "edge1": [2, 0, 0], "edge2": [0, 2, 0], "material": "screen"}],
    "lights": [{"type": "point", "position": [0, 0, 0], "intensity": 1}]
  })";
  expectOneLineError(run("render " + (dir / "point.json").string() + " --far-field --out " +
                         (dir / "b.exr").string()),
                     "--far-field");
  // The tone curve reaches the PNG only; an unknown one is named.
  ASSERT_EQ(run(base + (dir / "clip.exr").string() + " --tone clip").status, 0);
  ASSERT_EQ(run(base + (dir / "filmic.exr").string()).status, 0);
  EXPECT_EQ(luxfield::readExr(dir / "clip.exr").data(),
            luxfield::readExr(dir / "filmic.exr").data());
  EXPECT_NE(luxfield::readImage(dir / "clip.png").data(),
            luxfield::readImage(dir / "filmic.png").data());
  expectOneLineError(run(base + (dir / "b.exr").string() + " --tone aces"),
                     "--tone: unknown tone curve 'aces'");
  expectOneLineError(run(base + (dir / "b.exr").string() + " --seeds 0"), "--seeds");
  EXPECT_FALSE(fs::exists(dir / "b.exr"));
}

// Hostile input, third round: values that are not finite, a table nobody can write,
// JSON nested 50,000 deep (a stack overflow before).
TEST_F(Cli, NonFiniteValuesUnwritableTablesAndDeepJsonAreRefused) {
  const std::string lf = (dir / "b.lf.exr").string();
  ASSERT_EQ(run("synth --views 5x5 --window 24x24 --spread 0.2 --out " + lf).status, 0);
  const std::string project = "project " + lf +
                              " --distance 50mm --size 50mmx50mm --res 8x8 --out " +
                              (dir / "p.exr").string();
  expectOneLineError(run(project + " --exposure nan"), "--exposure: 'nan' is not a finite number");
  expectOneLineError(run(project + " --exposure 1e999"),
                     "--exposure: '1e999' is not a finite number");
  EXPECT_FALSE(fs::exists(dir / "p.exr"));
  expectOneLineError(run("sampler " + lf + " --table " + (dir / "nodir" / "x.sampler").string()),
                     "--table:");
  std::ofstream(dir / "deep.json")
      << "{\"camera\": {\"eye\": [0, 0, 0], \"target\": [0, 0, 1]}, \"shapes\": "
      << std::string(50000, '[') << std::string(50000, ']') << "}";
  expectOneLineError(
      run("render " + (dir / "deep.json").string() + " --out " + (dir / "d.exr").string()),
      "deep.json: line 1: nested deeper than 128 levels");
  EXPECT_FALSE(fs::exists(dir / "d.exr"));
}

// Work that cannot finish or fit is refused up front, naming the option: a
// plan's far plane of 1000 m never finished and 1e9 m ended in an internal error; two billion
// photons traced for hours before the maps failed to fit.
TEST_F(Cli, UnboundedWorkIsRefusedUpFront) {
  expectOneLineError(run("plan --luminaire maglite --distances 250mm..1000m --pilots 0"),
                     "--distances: the far plane at 1000 m is 45455 lamp sizes");
  expectOneLineError(run("plan --luminaire maglite --distances 250mm..1e9m --pilots 0"),
                     "--distances");
  expectOneLineError(run("plan --aperture 20mm --beam 20deg --distances 1e6m..2e6m --pilots 0"),
                     "--distances");
  std::ofstream(dir / "sphere.json")
      << R"({"camera": {"eye": [0, 0, 0], "target": [0, 0, 1], "resolution": [8, 8]},
    "materials": {"w": {"type": "diffuse", "albedo": 0.5}},
    "shapes": [{"type": "sphere", "centre": [0, 0, 5], "radius": 1, "material": "w"}],
    "lights": [{"type": "point", "position": [0, 0, 0.5], "power": 3}]})";
  expectOneLineError(
      run("render " + (dir / "sphere.json").string() +
          " --integrator photonmap --photons 2000000000 --out " + (dir / "x.exr").string()),
      "--photons: 2000000000 direct, 2000000000 global and 500000000 caustic photons need about "
      "504 GB");
  EXPECT_FALSE(fs::exists(dir / "x.exr"));
  // import's grid named by its option (a geometry error named none): a step of 1000 m for a 10 mm
  // footprint, and a distance beyond the geometry's 1000 m.
  const std::string rays = (fs::path(LUXFIELD_TEST_DATA) / "tm25" /
                            "rayfile_LERTDUW_S2WP_green_100k_20161013_IES_TM25.TM25RAY")
                               .string();
  expectOneLineError(
      run("import " + rays + " --spacing 1000m --out " + (dir / "i.lf.exr").string()),
      "--spacing: 1e+06 mm is more than 4 times the rays' footprint on S");
  expectOneLineError(
      run("import " + rays + " --distance 1e6m --out " + (dir / "i.lf.exr").string()),
      "the geometry planned from the rays and the spacing, views and distance asked for: geometry: "
      "d (distance S to M) must be a positive length of at most 1000 m, got 1e+06 m");
  EXPECT_FALSE(fs::exists(dir / "i.lf.exr"));
}

// Plan, the budget and the study on the command line.
TEST_F(Cli, PlanPrintsARecommendationAndItsSimulateLine) {
  // A lamp without a model: a recommendation, no simulate line (there is nothing to simulate).
  Result r =
      run("plan --aperture 20mm --beam 20deg --accuracy 20% --resolution 24 --max-views 9 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["luminaire"], "cone");
  EXPECT_TRUE(j["recommended"]["feasible"].get<bool>());
  EXPECT_FALSE(j.contains("simulate"));
  // A virtual luminaire: the simulate line runs as it is (with --out appended).
  r =
      run("plan --luminaire maglite --focus-offset 0.5mm --accuracy 20% --resolution 24 "
          "--max-views 9 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("simulate"));
  std::string line;
  for (size_t i = 1; i < j["simulate"].size(); ++i)
    line += " " + j["simulate"][i].get<std::string>();
  EXPECT_NE(line.find("--param focus-offset=0.5mm"), std::string::npos) << line;
  const Result s = run(line + " --out " + (dir / "p.lf.exr").string());
  EXPECT_EQ(s.status, 0) << s.err;
  EXPECT_TRUE(fs::exists(dir / "p.lf.exr"));
  // Errors.
  expectOneLineError(run("plan"), "--luminaire");
  expectOneLineError(run("plan --luminaire maglite --accuracy 0"), "--accuracy");
  expectOneLineError(run("plan --luminaire maglite --distances 1m"), "--distances");
  expectOneLineError(run("plan --luminaire maglite --distances 1m..250mm"), "near plane");
  expectOneLineError(run("plan --aperture 20mm --beam 20deg --verify"), "--verify");
  expectOneLineError(run("plan --luminaire maglite --setup C"), "--setup");
  expectOneLineError(
      run("simulate --luminaire maglite --views 3x3 --budget --evaluate 1cubit --out " +
          (dir / "b.lf.exr").string()),
      "--evaluate");
  EXPECT_FALSE(fs::exists(dir / "b.lf.exr"));
  expectOneLineError(run("study convergence --levels 5 --out " + (dir / "c").string()), "--levels");
  // Refused after its folder was made (the photon limit is checked there): none is left behind.
  expectOneLineError(run("study convergence --max-photons 5 --out " + (dir / "c2").string()),
                     "--max-photons");
  EXPECT_FALSE(fs::exists(dir / "c2"));
  expectOneLineError(run("compare " + (dir / "p.lf.exr").string() + " x.exr --luminaire maglite"),
                     "one light field");
}

// Ray files are recognised by what they are, whatever their name; a manufacturer's measured file
// is imported into a light field that keeps its flux and its header; the rays' own irradiance is
// `project RAYFILE`.
TEST_F(Cli, RayFilesAreRecognisedByContentImportedAndProjected) {
  const fs::path real = fs::path(LUXFIELD_TEST_DATA) / "tm25" /
                        "rayfile_LERTDUW_S2WP_green_100k_20161013_IES_TM25.TM25RAY";
  const Result info = run("info " + real.string() + " --json");
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_EQ(nlohmann::json::parse(info.out)["rays"], 100000);
  // The content decides: the same bytes named .ray, .tm25ray and even .exr.
  for (const char* name : {"led.ray", "led.tm25ray", "led.exr"}) {
    fs::copy_file(real, dir / name);
    EXPECT_EQ(run("info " + (dir / name).string()).status, 0) << name;
  }
  std::ofstream(dir / "junk.TM25RAY") << "hello";
  expectOneLineError(run("info " + (dir / "junk.TM25RAY").string()), "looked for");
  // Import: the flux captured, the header kept.
  const std::string lf = (dir / "led.lf.exr").string();
  const Result imp = run("import " + real.string() + " --out " + lf);
  ASSERT_EQ(imp.status, 0) << imp.err;
  EXPECT_NE(imp.out.find("captured"), std::string::npos) << imp.out;
  const nlohmann::json j = nlohmann::json::parse(run("info " + lf + " --json").out);
  EXPECT_EQ(j["summary"]["totalFluxUnit"], "lm");
  const double flux = j["summary"]["totalFlux"][0].get<double>();
  EXPECT_NEAR(flux, 337 * 0.99, 0.01 * 337);  // about 1 % is steeper than 80 degrees
  const nlohmann::json prov = j["provenance"]["source"];
  EXPECT_EQ(prov["creationMethod"], "measurement");
  EXPECT_NEAR(prov["luminousFluxHeader"].get<double>(), 337, 1e-3);
  // The rays' own irradiance, with their counts.
  const Result pr =
      run("project " + real.string() + " --distance 100mm --size 150mmx150mm --res 8x8 --out " +
          (dir / "rays.exr").string() + " --counts " + (dir / "counts.exr").string());
  ASSERT_EQ(pr.status, 0) << pr.err;
  EXPECT_NE(pr.out.find("lm/m^2, photometric"), std::string::npos) << pr.out;
  EXPECT_TRUE(fs::exists(dir / "counts.exr"));
  // The imported LED lights a scene: a diffuse screen 100 mm in front of it, path traced.
  std::ofstream(dir / "led_screen.json") << R"({
    "camera": {"type": "orthographic", "eye": [0, 0, 0.05], "target": [0, 0, 1], "width": 0.15, "resolution": [12, 12]},
    "materials": {"screen": {"type": "diffuse", "albedo": 0.8}},
    "shapes": [{"type": "quad", "corner": [-1, -1, 0.1], "edge1": [2, 0, 0], "edge2": [0, 2, 0], "material": "screen"}],
    "lights": [{"type": "lightfield", "file": "led.lf.exr"}]
  })";
  const Result rr = run("--quiet render " + (dir / "led_screen.json").string() + " --spp 8 --out " +
                        (dir / "led.exr").string());
  ASSERT_EQ(rr.status, 0) << rr.err;
  EXPECT_TRUE(fs::exists(dir / "led.png"));
  // Its mean radiance is albedo / pi times the mean irradiance the rays themselves put there.
  auto mean = [](const luxfield::Image& img) {
    double sum = 0;
    for (float x : img.data()) sum += x;
    return sum / static_cast<double>(img.data().size());
  };
  const double rendered = mean(luxfield::readExr(dir / "led.exr")),
               binned = mean(luxfield::readExr(dir / "rays.exr"));
  EXPECT_NEAR(rendered, 0.8 / 3.14159265358979 * binned, 0.05 * 0.8 / 3.14159265358979 * binned);
  // Refused: an output over the input, a light field as a ray file.
  expectOneLineError(
      run("import " + (dir / "led.ray").string() + " --out " + (dir / "led.ray").string()),
      "--out");
  expectOneLineError(run("import " + lf + " --out " + (dir / "again.lf.exr").string()),
                     "not a TM-25 ray file");
  EXPECT_FALSE(fs::exists(dir / "again.lf.exr"));
}

// No command writes over one of its inputs, whatever the path's spelling; the
// table cache replaces only a table.
TEST_F(Cli, NoCommandWritesOverItsInput) {
  const std::string lf = (dir / "a.lf.exr").string();
  ASSERT_EQ(run("synth --views 3x3 --window 12x12 --out " + lf).status, 0);
  const auto size = fs::file_size(lf);
  expectOneLineError(run("project " + lf + " --out " + lf), "is an input");
  expectOneLineError(run("project " + lf + " --out " + (dir / "." / "a.lf.exr").string()),
                     "is an input");
  fs::create_hard_link(lf, dir / "b.lf.exr");
  expectOneLineError(run("project " + lf + " --out " + (dir / "b.lf.exr").string()), "is an input");
  // The scene's own light field is an input of render.
  std::ofstream(dir / "s.json") << screenScene("8, 8");
  expectOneLineError(run("render " + (dir / "s.json").string() + " --spp 1 --out " + lf),
                     "is an input");
  // A table may not replace another file.
  std::ofstream(dir / "notes.txt") << "mine";
  expectOneLineError(
      run("sampler " + lf + " --table " + (dir / "notes.txt").string() + " --rebuild"),
      "not a luxfield emission table");
  expectOneLineError(run("sampler " + lf + " --table " + lf + " --rebuild"), "is an input");
  // process: nothing of the capture folder.
  fs::create_directories(dir / "cap");
  std::ofstream(dir / "cap" / "capture.json") << "{}";
  expectOneLineError(run("process " + (dir / "cap").string() + " --out " +
                         (dir / "cap" / "capture.json").string()),
                     "is inside the capture folder");
  EXPECT_EQ(fs::file_size(dir / "cap" / "capture.json"), 2u);
  EXPECT_EQ(fs::file_size(lf), size);
  std::ifstream notes(dir / "notes.txt");
  std::string text;
  notes >> text;
  EXPECT_EQ(text, "mine");
}

// Every size has an upper bound where it is parsed, the same from the CLI and from files (these
// ended in bad_alloc naming nothing, wrapped to 1 x 1, or ran for ever).
TEST_F(Cli, EverySizeIsBoundedWhereItIsParsed) {
  const std::string lf = (dir / "a.lf.exr").string();
  ASSERT_EQ(run("synth --views 3x3 --window 12x12 --out " + lf).status, 0);
  const std::string out = (dir / "x").string();
  expectOneLineError(run("ies " + lf + " --resolution 0.001deg --out " + out + ".ies"),
                     "--resolution");
  expectOneLineError(run("ies " + lf + " --rays 18446744073709551615 --out " + out + ".ies"),
                     "--rays");
  expectOneLineError(run("sampler " + lf + " --photons 18446744073709551615"), "--photons");
  expectOneLineError(run("rays " + lf + " --count 18446744073709551615 --out " + out + ".tm25"),
                     "--count");
  expectOneLineError(
      run("project " + lf + " --distance 1m --size 1mx1m --res 4294967297x1 --out " + out + ".exr"),
      "--res");
  expectOneLineError(
      run("simulate --luminaire maglite --sensor-res 100000x100 --out " + out + ".lf.exr"),
      "--sensor-res");
  expectOneLineError(run("simulate --luminaire maglite --max-photons 9223372036854775807 --out " +
                         out + ".lf.exr"),
                     "--max-photons");
  expectOneLineError(
      run("process " + dir.string() + " --supersample 100000 --out " + out + ".lf.exr"),
      "--supersample");
  std::ofstream(dir / "s.json") << screenScene("8, 8");
  expectOneLineError(
      run("render " + (dir / "s.json").string() + " --res 100000x100000 --out " + out + ".exr"),
      "16384");
  expectOneLineError(
      run("render " + (dir / "s.json").string() +
          " --integrator photonmap --photons 18446744073709551615 --out " + out + ".exr"),
      "--photons");
  // The scene file's resolution is read as 64-bit before it is narrowed: [4294967297, 1] wrapped to
  // 1 x 1.
  std::ofstream(dir / "wrap.json") << screenScene("4294967297, 1");
  expectOneLineError(
      run("render " + (dir / "wrap.json").string() + " --spp 1 --out " + out + ".exr"),
      "camera.resolution");
  // A bad option is one line and exit 1, like every other error.
  const Result bad = run("sampler " + lf + " --photons -3");
  EXPECT_EQ(bad.status, 1);
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_FALSE(fs::exists(out + ".exr"));
  EXPECT_FALSE(fs::exists(out + ".ies"));
  EXPECT_FALSE(fs::exists(out + ".tm25"));
}

// An output's extension matches what is written: a light field is an .exr
// (synth --out a.png wrote an OpenEXR file named .png), refused before any work.
TEST_F(Cli, ALightFieldIsWrittenOnlyUnderAnExrName) {
  expectOneLineError(run("synth --views 3x3 --window 8x8 --out " + (dir / "a.png").string()),
                     ".exr");
  expectOneLineError(run("simulate --luminaire maglite --out " + (dir / "a.txt").string()), ".exr");
  expectOneLineError(run("import " +
                         (fs::path(LUXFIELD_TEST_DATA) / "tm25" /
                          "rayfile_LERTDUW_S2WP_green_100k_20161013_IES_TM25.TM25RAY")
                             .string() +
                         " --out " + (dir / "a.tm25").string()),
                     ".exr");
  EXPECT_FALSE(fs::exists(dir / "a.png"));
  EXPECT_FALSE(fs::exists(dir / "a.txt"));
  EXPECT_FALSE(fs::exists(dir / "a.tm25"));
  ASSERT_EQ(run("synth --views 3x3 --window 8x8 --out " + (dir / "a.LF.EXR").string()).status, 0);
}

// What bounds cannot catch (a request larger than this machine) is still one line naming the
// command, exit 1 ("internal error: std::bad_alloc"). Not under ASan, which
// reserves more address space than the limit.
#if !defined(__SANITIZE_ADDRESS__)
TEST_F(Cli, OutOfMemoryIsOneLineNamingTheCommand) {
  const std::string lf = (dir / "a.lf.exr").string();
  ASSERT_EQ(run("synth --views 3x3 --window 12x12 --out " + lf).status, 0);
  const fs::path err = dir / "err.txt";
  const std::string cmd = "ulimit -v 1500000; " + std::string(LUXFIELD_BIN) + " -q project " + lf +
                          " --distance 1m --size 1mx1m --res 16384x16384 --out " +
                          (dir / "big.exr").string() + " 2>" + err.string();
  const int status = std::system(("sh -c '" + cmd + "'").c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("out of memory running `luxfield -q project"), std::string::npos) << text;
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1) << text;
  EXPECT_FALSE(fs::exists(dir / "big.exr"));
}
#endif

// Every option of every subcommand appears in the README or docs/ (21 were documented
// nowhere). Subcommands come from `luxfield --help`, options from each one's `--help`.
TEST_F(Cli, EveryOptionOfEverySubcommandIsDocumented) {
  const fs::path root = fs::path(LUXFIELD_TEST_DATA).parent_path().parent_path();
  std::string docs;
  auto append = [&](const fs::path& p) {
    std::ifstream in(p);
    docs.append(std::istreambuf_iterator<char>(in), {});
  };
  append(root / "README.md");
  for (const auto& e : fs::directory_iterator(root / "docs"))
    if (e.path().extension() == ".md") append(e.path());
  const Result top = run("--help");
  ASSERT_EQ(top.status, 0);
  std::vector<std::string> subcommands;
  {
    std::istringstream in(top.out);
    bool listing = false;
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("Subcommands:", 0) == 0) {
        listing = true;
        continue;
      }
      std::istringstream words(line);
      std::string first;
      if (listing && line.size() > 2 && line[0] == ' ' && (words >> first))
        subcommands.push_back(first);
    }
  }
  ASSERT_GE(subcommands.size(), 15u) << top.out;
  std::vector<std::string> missing;
  int options = 0;
  for (const std::string& sub : subcommands) {
    const Result help = run(sub + " --help");
    ASSERT_EQ(help.status, 0) << sub;
    std::istringstream in(help.out);
    for (std::string line; std::getline(in, line);) {
      // Option lines start with spaces, then "-x," or "--name".
      std::istringstream words(line);
      std::string first;
      if (line.empty() || line[0] != ' ' || !(words >> first)) continue;
      if (first.size() == 3 && first[0] == '-' && first[2] == ',' && !(words >> first)) continue;
      if (first.rfind("--", 0) != 0 || first.find(':') != std::string::npos)
        continue;  // not a wrapped description
      const std::string name = first.substr(0, first.find_first_of(" ="));
      if (name == "--help") continue;
      ++options;
      if (docs.find(name) == std::string::npos) missing.push_back(sub + " " + name);
    }
  }
  EXPECT_GT(options, 150);
  std::string list;
  for (const std::string& m : missing) list += "\n  " + m;
  EXPECT_TRUE(missing.empty()) << "options documented nowhere:" << list;
}

// EULUMDAT files are recognised by content (a copy without its extension too): info names the
// symmetry and the flux against the stated light output ratio, project draws the far field, a
// scene's "ies" light takes one, and a file that breaks the format is refused naming its line.
TEST_F(Cli, EulumdatFilesReadLikeIesFiles) {
  const fs::path src = fs::path(LUXFIELD_TEST_DATA) / "ldt" / "road_luminaire.ldt";
  const fs::path copy = dir / "road_without_extension";
  fs::copy_file(src, copy);
  const Result info = run("info " + copy.string() + " --json");
  ASSERT_EQ(info.status, 0) << info.err;
  const nlohmann::json j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["format"], "EULUMDAT");
  EXPECT_EQ(j["symmetryIndicator"], 3);
  EXPECT_NEAR(j["lightOutputRatio"].get<double>(), j["statedLightOutputRatio"].get<double>(), 1.0);
  // The photometric summary: its flux and light output ratio are the header's, its zonal bands
  // add up to the flux, a road luminaire shines only downwards.
  const nlohmann::json& ph = j["photometry"];
  EXPECT_NEAR(ph["flux"].get<double>(), j["zonalLumens"].get<double>(),
              1e-9 * ph["flux"].get<double>());
  EXPECT_NEAR(ph["lightOutputRatio"].get<double>(), j["lightOutputRatio"].get<double>(), 1e-9);
  double bands = 0;
  for (const auto& z : ph["zonalFlux"]) bands += z.get<double>();
  EXPECT_NEAR(bands, ph["flux"].get<double>(), 2e-3 * ph["flux"].get<double>());
  EXPECT_NEAR(ph["downwardFraction"].get<double>(), 100, 1e-6);
  EXPECT_GT(ph["beamAngle"]["C90-C270"].get<double>(), 0);
  const std::string out = (dir / "road.exr").string();
  // One length is a square plane: the same image as the pair.
  ASSERT_EQ(run("--quiet project " + src.string() + " --distance 8m --size 30m --res 24x24 --out " +
                (dir / "square.exr").string())
                .status,
            0);
  const Result p =
      run("project " + src.string() + " --distance 8m --size 30mx30m --res 24x24 --out " + out);
  ASSERT_EQ(p.status, 0) << p.err;
  const luxfield::Image img = luxfield::readImage(out);
  float peak = 0;
  for (float v : img.data()) peak = std::max(peak, v);
  EXPECT_GT(peak, 0.0f);
  EXPECT_EQ(luxfield::readImage(dir / "square.exr").data(), img.data());
  // A scene lit by it renders.
  const fs::path scene = dir / "road.json";
  std::ofstream(scene) << R"({"camera": {"eye": [0, 0, -3], "target": [0, 0, 0], "fov": 60},
    "materials": {"white": {"type": "diffuse", "albedo": 0.8}},
    "shapes": [{"type": "quad", "corner": [-10, -10, 8], "edge1": [20, 0, 0], "edge2": [0, 20, 0], "material": "white"}],
    "lights": [{"type": "ies", "file": ")" +
                              src.string() + R"("}]})";
  const Result r = run("render " + scene.string() + " --spp 1 --res 16x12 --out " +
                       (dir / "road_render.exr").string());
  EXPECT_EQ(r.status, 0) << r.err;
  // Line 4 (Mc) made 10^9: refused with the line.
  std::ifstream in(src);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  size_t at = 0;
  for (int i = 1; i < 4; ++i) at = text.find('\n', at) + 1;
  text.replace(at, text.find('\n', at) - at, "1000000000");
  const fs::path bad = dir / "bad.ldt";
  std::ofstream(bad, std::ios::binary) << text;
  const Result refused = run("info " + bad.string());
  EXPECT_NE(refused.status, 0);
  EXPECT_NE(refused.err.find("line 4"), std::string::npos) << refused.err;
}

// filters writes a new or empty folder, as calibrate and --write-capture do: the slides already
// there are not replaced.
TEST_F(Cli, FiltersRefuseAFolderThatHoldsFiles) {
  const std::string out = (dir / "slides").string();
  ASSERT_EQ(run("--quiet filters --dual-width 5mm --dpi 300 --out " + out).status, 0);
  const auto before = fs::last_write_time(dir / "slides" / "dual_positive.png");
  expectOneLineError(run("filters --dual-width 6mm --dpi 300 --out " + out), "not an empty folder");
  EXPECT_EQ(fs::last_write_time(dir / "slides" / "dual_positive.png"), before);
  fs::create_directories(dir / "empty");
  EXPECT_EQ(
      run("--quiet filters --dual-width 5mm --dpi 300 --out " + (dir / "empty").string()).status,
      0);
}

// ies writes EULUMDAT by the extension (or --format): a light field's .ldt and .ies describe the
// same far field, and an LDT converts to IES and back with its flux.
TEST_F(Cli, IesWritesEulumdatAndConvertsBothWays) {
  const std::string lf = (dir / "beam.lf.exr").string();
  ASSERT_EQ(run("--quiet synth --views 5x5 --window 24x24 --spread 0.2 --out " + lf).status, 0);
  const std::string common = " --resolution 5deg --rays 400000 --luminous-flux 250lm --seed 3";
  ASSERT_EQ(run("--quiet ies " + lf + common + " --out " + (dir / "beam.ies").string()).status, 0);
  const Result w = run("ies " + lf + common + " --out " + (dir / "beam.ldt").string());
  ASSERT_EQ(w.status, 0) << w.err;
  const auto info = [&](const std::string& f) {
    const Result r = run("info " + (dir / f).string() + " --json");
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out);
  };
  const nlohmann::json ies = info("beam.ies"), ldt = info("beam.ldt");
  EXPECT_EQ(ldt["format"], "EULUMDAT");
  EXPECT_NEAR(ldt["zonalLumens"].get<double>(), ies["zonalLumens"].get<double>(),
              1e-3 * ies["zonalLumens"].get<double>());
  EXPECT_NEAR(ldt["peakCandela"].get<double>(), ies["peakCandela"].get<double>(),
              5e-3 * ies["peakCandela"].get<double>());
  // Conversion both ways.
  const fs::path road = fs::path(LUXFIELD_TEST_DATA) / "ldt" / "road_luminaire.ldt";
  ASSERT_EQ(run("--quiet ies " + road.string() + " --out " + (dir / "road.ies").string()).status,
            0);
  ASSERT_EQ(run("--quiet ies " + (dir / "road.ies").string() + " --format ldt --out " +
                (dir / "road.ldt").string())
                .status,
            0);
  const nlohmann::json back = info("road.ldt");
  EXPECT_EQ(back["symmetryIndicator"], 3);
  EXPECT_NEAR(back["zonalLumens"].get<double>(), info("road.ies")["zonalLumens"].get<double>(),
              1e-3 * back["zonalLumens"].get<double>());
  expectOneLineError(
      run("ies " + road.string() + " --format ldt --out " + (dir / "x.ies").string()),
      "must end in .ldt");
  // The polar diagram beside the far field (SVG or PNG); anything else refused before writing.
  const Result polar = run("ies " + road.string() + " --out " + (dir / "p.ies").string() +
                           " --polar " + (dir / "road_polar.svg").string());
  ASSERT_EQ(polar.status, 0) << polar.err;
  EXPECT_NE(polar.out.find("polar diagram"), std::string::npos);
  const std::string svg = luxfield::readTextFile(dir / "road_polar.svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  for (const char* bad : {"road_polar.jpg", "p2.ies"}) {
    const Result r = run("ies " + road.string() + " --out " + (dir / "p2.ies").string() +
                         " --polar " + (dir / bad).string());
    EXPECT_NE(r.status, 0) << bad;
    EXPECT_NE(r.err.find("--polar"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "p2.ies")) << bad;
  }
}

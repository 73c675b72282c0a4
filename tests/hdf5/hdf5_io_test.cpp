// The hdf5 layer: StrainHdf5Reader and ShapeHdf5Writer. Input files are made here with the
// HDF5 C library directly (not with the writer under test); the files the CLI writes are read
// by h5py, an independent reader, in python/tests/test_hdf5.py.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <hdf5.h>

#include "beamsense/core/error.hpp"
#include "beamsense/hdf5/hdf5_io.hpp"

using namespace beamsense;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / fmt::format("beamsense_hdf5_test_{}", ::getpid());
  fs::create_directories(d);
  return d;
}

/// A small file builder on the raw C API.
struct File {
  hid_t id;
  explicit File(const fs::path& p) : id(H5Fcreate(p.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT)) {}
  ~File() { H5Fclose(id); }
  hid_t dataset(const char* name, hid_t type, std::vector<hsize_t> dims, const void* data) const {
    const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
    const hid_t d = H5Dcreate2(id, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    H5Sclose(space);
    return d;
  }
  void doubles(const char* name, std::vector<hsize_t> dims, const std::vector<double>& data) const {
    H5Dclose(dataset(name, H5T_NATIVE_DOUBLE, std::move(dims), data.data()));
  }
  static void strings(hid_t object, const char* name, const std::vector<std::string>& values) {
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    const hsize_t n = values.size();
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t a = H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    std::vector<const char*> p;
    for (const auto& v : values) p.push_back(v.c_str());
    H5Awrite(a, type, p.data());
    H5Aclose(a), H5Sclose(space), H5Tclose(type);
  }
  static void string(hid_t object, const char* name, const std::string& value) {
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, value.size());  // fixed length, as MATLAB and some DAQ exports write them
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t a = H5Acreate2(object, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, type, value.c_str());
    H5Aclose(a), H5Sclose(space), H5Tclose(type);
  }
};

const std::vector<std::string> kChannels{"a", "b", "c"};

/// frames x 3 strains: value(f, c) = (f + 1) * 1e-6 * (c + 1), time f * 0.01.
void matrix_file(const fs::path& p, int frames, const std::vector<std::string>& names = {"c", "a", "b"}) {
  File f(p);
  std::vector<double> t(static_cast<std::size_t>(frames)), s;
  for (int i = 0; i < frames; ++i) {
    t[static_cast<std::size_t>(i)] = 0.01 * i;
    for (const std::string& n : names) s.push_back((i + 1) * 1e-6 * (n[0] - 'a' + 1));
  }
  f.doubles("/time", {static_cast<hsize_t>(frames)}, t);
  const hid_t d = f.dataset("/strains", H5T_NATIVE_DOUBLE, {static_cast<hsize_t>(frames), names.size()}, s.data());
  File::strings(d, "channels", names);
  H5Dclose(d);
}

std::string error_of(const fs::path& p, std::vector<std::string> channels = kChannels) {
  try {
    StrainHdf5Reader r(p, std::move(channels));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(StrainHdf5Reader, MatrixLayoutIsReadByNameInAnyColumnOrderAndAcrossBlocks) {
  const fs::path dir = temp_dir(), p = dir / "m.h5";
  matrix_file(p, 100);
  for (int block : {1, 7, 100, 65536}) {  // frames split over blocks of every size
    StrainHdf5Reader r(p, kChannels, StrainHdf5Options{block});
    EXPECT_EQ(r.frame_count(), 100);
    EXPECT_EQ(r.source(), p.string() + ":/strains");
    Eigen::VectorXd v(3);
    double t = -1;
    int f = 0;
    while (r.next(t, v)) {
      EXPECT_DOUBLE_EQ(t, 0.01 * f) << block;
      for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(v[c], (f + 1) * 1e-6 * (c + 1)) << block << " " << f;
      ++f;
      EXPECT_EQ(r.row(), f);
    }
    EXPECT_EQ(f, 100) << block;
  }
  fs::remove_all(dir);
}

// h5py's dtype "S" and many DAQ exports write fixed-length names null- or space-padded; a name
// that fills the width must keep its last character.
TEST(StrainHdf5Reader, FixedLengthNamesPaddedWithNullsOrSpacesAreReadWhole) {
  const fs::path dir = temp_dir();
  for (const H5T_str_t pad : {H5T_STR_NULLPAD, H5T_STR_SPACEPAD, H5T_STR_NULLTERM}) {
    const fs::path p = dir / fmt::format("pad{}.h5", static_cast<int>(pad));
    {
      File f(p);
      f.doubles("/time", {1}, {0});
      const hid_t d = f.dataset("/strains", H5T_NATIVE_DOUBLE, std::vector<hsize_t>{1, 2},
                                std::vector<double>{1e-6, 2e-6}.data());
      const hid_t type = H5Tcopy(H5T_C_S1);
      H5Tset_size(type, 11);  // "s1_sg1_axial" is 12: names of 11 and 3 characters
      H5Tset_strpad(type, pad);
      const hsize_t n = 2;
      const hid_t space = H5Screate_simple(1, &n, nullptr);
      const hid_t a = H5Acreate2(d, "channels", type, space, H5P_DEFAULT, H5P_DEFAULT);
      char buf[22];
      std::fill(buf, buf + 22, pad == H5T_STR_SPACEPAD ? ' ' : '\0');
      std::copy_n("s1_sg1_shea", 11, buf);
      std::copy_n("abc", 3, buf + 11);
      if (pad == H5T_STR_NULLTERM) buf[10] = '\0';  // null-terminated: 10 characters fit
      H5Awrite(a, type, buf);
      H5Aclose(a), H5Sclose(space), H5Tclose(type), H5Dclose(d);
    }
    const std::string first = pad == H5T_STR_NULLTERM ? "s1_sg1_she" : "s1_sg1_shea";
    StrainHdf5Reader r(p, {"abc", first});
    Eigen::VectorXd v(2);
    double t;
    ASSERT_TRUE(r.next(t, v)) << static_cast<int>(pad);
    EXPECT_DOUBLE_EQ(v[0], 2e-6);
    EXPECT_DOUBLE_EQ(v[1], 1e-6);
  }
  fs::remove_all(dir);
}

TEST(ShapeHdf5Writer, AWriterMovedOntoAnUncommittedOneLeavesNoTemporary) {
  const fs::path dir = temp_dir();
  {
    ShapeHdf5Writer a(dir / "a.h5", {1.0}, false, false, ShapeHdf5Metadata{});
    ShapeHdf5Writer b(dir / "b.h5", {1.0}, false, false, ShapeHdf5Metadata{});
    a = std::move(b);  // a's temporary must go
    EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 0);
  fs::remove_all(dir);
}

TEST(StrainHdf5Reader, SeekStartsATimeChunkAtItsFrame) {
  const fs::path dir = temp_dir(), p = dir / "m.h5";
  matrix_file(p, 50);
  StrainHdf5Reader r(p, kChannels, StrainHdf5Options{8});
  Eigen::VectorXd v(3);
  double t;
  ASSERT_TRUE(r.next(t, v));  // a block is buffered: seek must drop it
  r.seek(37);
  ASSERT_TRUE(r.next(t, v));
  EXPECT_DOUBLE_EQ(t, 0.37);
  EXPECT_DOUBLE_EQ(v[2], 38 * 3e-6);
  EXPECT_EQ(r.row(), 38);
  r.seek(50);
  EXPECT_FALSE(r.next(t, v));
  EXPECT_THROW(r.seek(51), InputError);
  EXPECT_THROW(r.seek(-1), InputError);
  fs::remove_all(dir);
}

TEST(StrainHdf5Reader, PerChannelDatasetsWithUnitsAndIntegerData) {
  const fs::path dir = temp_dir(), p = dir / "c.h5";
  {
    File f(p);
    f.doubles("/time", {4}, {0, 1, 2, 3});
    const hid_t g = H5Gcreate2(f.id, "/channels", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(g);
    const std::vector<int> ints{10, 20, 30, 40};  // integer microstrain, as some DAQs store counts
    for (const std::string& n : kChannels) {
      const hid_t d = f.dataset(("/channels/" + n).c_str(), H5T_NATIVE_INT, {4}, ints.data());
      File::string(d, "units", n == "b" ? "microstrain" : "strain");
      H5Dclose(d);
    }
  }
  StrainHdf5Reader r(p, kChannels);
  Eigen::VectorXd v(3);
  double t;
  ASSERT_TRUE(r.next(t, v));
  EXPECT_DOUBLE_EQ(v[0], 10.0);
  EXPECT_DOUBLE_EQ(v[1], 10e-6);
  EXPECT_EQ(r.source(), p.string());
  fs::remove_all(dir);
}

TEST(StrainHdf5Reader, BadFilesAreRefusedNamingTheFileTheObjectAndWhatWasExpected) {
  const fs::path dir = temp_dir();
  const auto expect = [&](const fs::path& p, const std::string& part, std::vector<std::string> ch = kChannels) {
    const std::string msg = error_of(p, std::move(ch));
    EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(part), std::string::npos) << msg;
  };
  expect(dir / "missing.h5", "no such file");
  std::ofstream(dir / "text.h5") << "time,a,b,c\n0,1,2,3\n";
  expect(dir / "text.h5", "not an HDF5 file");
  {
    File f(dir / "notime.h5");
    f.doubles("/strains", {1, 3}, {1, 2, 3});
  }
  expect(dir / "notime.h5", "no dataset /time");
  {
    File f(dir / "time2d.h5");
    f.doubles("/time", {2, 1}, {0, 1});
  }
  expect(dir / "time2d.h5", "/time: expected a 1-D dataset");
  {
    File f(dir / "flat.h5");
    f.doubles("/time", {3}, {0, 1, 2});
    f.doubles("/strains", {3}, {0, 1, 2});
  }
  expect(dir / "flat.h5", "/strains: expected a 2-D dataset (frames x channels)");
  {
    File f(dir / "nonames.h5");
    f.doubles("/time", {1}, {0});
    f.doubles("/strains", {1, 3}, {1, 2, 3});
  }
  expect(dir / "nonames.h5", "no attribute `channels`");
  matrix_file(dir / "short.h5", 2, {"a", "b"});
  expect(dir / "short.h5", "lacks 1 channel of the config: c");
  matrix_file(dir / "twice.h5", 2, {"a", "b", "a"});
  expect(dir / "twice.h5", "channel 'a' is named twice");
  {
    File f(dir / "frames.h5");
    f.doubles("/time", {2}, {0, 1});
    const std::vector<double> s(9, 0.0);
    const hid_t d = f.dataset("/strains", H5T_NATIVE_DOUBLE, {3, 3}, s.data());
    File::strings(d, "channels", kChannels);
    H5Dclose(d);
  }
  expect(dir / "frames.h5", "3 frames, but /time has 2");
  {
    File f(dir / "unit.h5");
    f.doubles("/time", {1}, {0});
    const hid_t d = f.dataset("/strains", H5T_NATIVE_DOUBLE, std::vector<hsize_t>{1, 3}, std::vector<double>{1, 2, 3}.data());
    File::strings(d, "channels", kChannels);
    File::string(d, "units", "mV/V");
    H5Dclose(d);
  }
  expect(dir / "unit.h5", "`units` is 'mV/V'; expected 'strain' or 'microstrain'");
  {
    File f(dir / "nochan.h5");
    f.doubles("/time", {1}, {0});
    f.doubles("/a", {1}, {0});
  }
  expect(dir / "nochan.h5", "2 of the config's 3 channel datasets are missing under / (e.g. /b)");
  fs::remove_all(dir);
}

TEST(ShapeHdf5Writer, WithoutCommitTheTargetIsLeftAsItWas) {
  const fs::path dir = temp_dir(), p = dir / "out.h5";
  std::ofstream(p) << "precious";
  {
    ShapeHdf5Writer w(p, {0.5, 1.0}, false, false, ShapeHdf5Metadata{});
    Shape s;
    s.v = s.w = s.phi = Eigen::VectorXd::Ones(2);
    w.write(0.0, s, SolveStatus::ok);
  }  // destroyed without commit: a failed run
  std::ifstream in(p);
  std::string text;
  in >> text;
  EXPECT_EQ(text, "precious");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);  // no temporary left
  Shape wrong;
  wrong.v = wrong.w = wrong.phi = Eigen::VectorXd::Ones(3);
  ShapeHdf5Writer w(p, {0.5, 1.0}, false, false, ShapeHdf5Metadata{});
  EXPECT_THROW(w.write(0.0, wrong, SolveStatus::ok), std::invalid_argument);
  EXPECT_THROW(ShapeHdf5Writer(dir / "no" / "such" / "dir.h5", {1.0}, false, false, ShapeHdf5Metadata{}), InputError);
  fs::remove_all(dir);
}

TEST(Hdf5Paths, TheExtensionSelectsTheFormat) {
  EXPECT_TRUE(is_hdf5_path("a/b.h5"));
  EXPECT_TRUE(is_hdf5_path("B.HDF5"));
  EXPECT_TRUE(is_hdf5_path("x.he5"));
  EXPECT_FALSE(is_hdf5_path("x.csv"));
  EXPECT_FALSE(is_hdf5_path("h5"));
}

// divitor compare A B: symmetric surface distance between two meshes, or a mesh and a
// point sample (the phantom's true-surface.ply).
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "core/error/error.h"
#include "core/mesh/mesh_file.h"
#include "core/mesh/surface_distance.h"

namespace divitor::cli {

namespace {

const char* kUsage =
    "usage: divitor compare A B [--samples N] [--seed S]\n"
    "  A, B: a mesh (.stl, .ply with faces, .obj) or a point cloud (.ply without faces,\n"
    "        optionally with nx ny nz normals). Prints the distance from A to B, from B to\n"
    "        A, and symmetric mean, 95th and 99th percentiles and maximum, in mm.\n"
    "  --samples N  points drawn uniformly on each mesh's surface (default 200000)\n"
    "  --seed S     random seed of the sampling (default 1)\n";

std::string describe(const SurfaceData& s) {
  if (const Mesh* m = std::get_if<Mesh>(&s)) return "mesh, " + std::to_string(m->triangles.size()) + " triangles";
  const PointCloud& c = std::get<PointCloud>(s);
  return "point cloud, " + std::to_string(c.points.size()) + " points" + (c.normals.empty() ? "" : " with normals");
}

void printDirection(const char* name, const DistanceStatistics& s) {
  std::printf("%s: mean %.4f mm, p95 %.4f mm, max %.4f mm, rms %.4f mm (%zu samples)\n", name, s.mean, s.p95, s.max,
              s.rms, s.samples);
  std::printf("%s p99: %.4f mm\n", name, s.p99);
}

int runCompare(const std::vector<std::string>& argv) {
  const Args args(argv, {"samples", "seed"}, {"help"});
  if (args.has("help")) {
    std::fputs(kUsage, stdout);
    return 0;
  }
  if (args.positionals().size() != 2) throwUsage(std::string("compare needs two files A B\n") + kUsage);
  SurfaceDistanceOptions options;
  const int samples = args.integer("samples", 200000);
  if (samples < 1) throwUsage("option --samples must be at least 1");
  options.samplesPerMesh = static_cast<size_t>(samples);
  const int seed = args.integer("seed", 1);
  if (seed < 0) throwUsage("option --seed must not be negative");
  options.seed = static_cast<uint64_t>(seed);

  const auto start = std::chrono::steady_clock::now();
  const SurfaceData a = readSurfaceFile(args.positionals()[0]);
  const SurfaceData b = readSurfaceFile(args.positionals()[1]);
  const SurfaceDistance d = surfaceDistance(a, b, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  std::printf("A: %s (%s)\n", args.positionals()[0].c_str(), describe(a).c_str());
  std::printf("B: %s (%s)\n", args.positionals()[1].c_str(), describe(b).c_str());
  printDirection("A to B", d.aToB);
  printDirection("B to A", d.bToA);
  std::printf("symmetric mean: %.4f mm\n", d.symmetric.mean);
  std::printf("symmetric p95: %.4f mm\n", d.symmetric.p95);
  std::printf("symmetric p99: %.4f mm\n", d.symmetric.p99);
  std::printf("symmetric max: %.4f mm\n", d.symmetric.max);
  std::printf("time: %.2f s\n", seconds);
  return 0;
}

const Registration reg{"compare", "surface distance between two meshes or a mesh and a point sample", runCompare};

}  // namespace

}  // namespace divitor::cli

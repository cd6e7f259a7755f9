// thermomap export: a run's map (or a map .ply) as LAS 1.4, one glTF GLB or a 3D Tiles tileset,
// in the site's CRS when given a georeference, for GIS, point-cloud and globe tools; and a tile
// store (a run's store.sqlite) as PLY, PCD or VTP, tile by tile.
#include <cstdio>
#include <optional>

#include "cli/commands.hpp"
#include "core/error.hpp"
#include "host/gis_export.hpp"
#include "host/store_export.hpp"

namespace thermomap::host {
namespace {

struct ExportArgs {
  std::string input, out, format, georef;
  std::vector<double> box;  // --box xmin ymin zmin xmax ymax zmax
};

bool isMapFile(const std::filesystem::path& p) {
  const std::string e = p.extension().string();
  return e == ".ply" || e == ".pcd" || e == ".vtp";
}

// The store an export to .ply/.pcd/.vtp reads: INPUT itself, or a run folder's store.sqlite.
std::filesystem::path storeOf(const std::string& input) {
  const std::filesystem::path p(input);
  if (std::filesystem::is_directory(p)) {
    if (std::filesystem::exists(p / "store.sqlite")) return p / "store.sqlite";
    throw InputError(input + ": no store.sqlite in this folder (a run with map.store off keeps none)");
  }
  return p;
}

int exportFromStore(const ExportArgs& a) {
  std::optional<Eigen::AlignedBox3d> box;
  if (!a.box.empty()) {
    if (a.box.size() != 6) throw UsageError("export: --box takes six numbers: xmin ymin zmin xmax ymax zmax");
    box = Eigen::AlignedBox3d(Eigen::Vector3d(a.box[0], a.box[1], a.box[2]), Eigen::Vector3d(a.box[3], a.box[4], a.box[5]));
    if (box->isEmpty()) throw UsageError("export: --box has a minimum above its maximum");
  }
  if (!a.format.empty() || !a.georef.empty())
    throw UsageError("export: --format and --georef are for .las, .glb and 3dtiles; a .ply, .pcd or .vtp is in the map frame");
  const std::filesystem::path store = storeOf(a.input);
  const StoreExportResult r = exportStore(store, a.out, box);
  std::printf("export: %zu points from %zu tiles of %s to %s\n", r.points, r.tiles, store.c_str(), a.out.c_str());
  return 0;
}

// --format, else what OUT's name asks for; a --format that OUT's extension contradicts is a
// usage error (LAS bytes in a .glb would open nowhere).
GisFormat chosenFormat(const ExportArgs& a) {
  if (a.format.empty()) return gisFormatOf(a.out);
  const GisFormat f = parseGisFormat(a.format, "--format");
  const std::filesystem::path out(a.out);
  const std::string ext = out.extension().string();
  if ((ext == ".las" || ext == ".glb") && gisFormatOf(out) != f)
    throw UsageError("export: --format " + a.format + " but --out '" + a.out + "' names a " + ext + " file");
  return f;
}

void printGeoreference(const Georeference& g, const std::string& path) {
  std::printf("export: %s in %s (%s)", path.c_str(), g.crsName.c_str(), g.crs.c_str());
  if (g.fit.fitted)
    std::printf(", fitted to %zu control points%s: residual RMS %.4f m, worst %.4f m", g.fit.residualsM.size(),
                g.fit.scaled ? " with scale" : "", g.fit.rmsM, g.fit.maxM);
  std::printf("\n");
}

}  // namespace

Command addExportCommand(CLI::App& app, const GlobalOptions& /*options*/) {
  auto args = std::make_shared<ExportArgs>();
  Command c;
  c.app = app.add_subcommand("export", "Export a map as LAS 1.4, glTF (GLB) or 3D Tiles for GIS, point-cloud and globe "
                                       "tools, or a tile store as PLY, PCD or VTP");
  c.app->add_option("input", args->input, "Output folder of thermomap map (map.ply, anomalies.json), a map .ply, or a "
                                          "tile store (store.sqlite) for .ply, .pcd and .vtp")->required();
  c.app->add_option("--out", args->out, "File or folder to write: .las, .glb, a folder for 3dtiles; .ply, .pcd or .vtp "
                                        "from a store")->required();
  c.app->add_option("--box", args->box, "With a store: only the points inside xmin ymin zmin xmax ymax zmax (m, map frame)")
      ->expected(6);
  c.app->add_option("--format", args->format, "las, glb or 3dtiles (default: by --out's extension)");
  c.app->add_option("--georef", args->georef, "Site YAML: the CRS and the map frame's transform into it (docs/configuration.md)");
  c.run = [args] {
    if (isMapFile(args->out)) return exportFromStore(*args);
    if (!args->box.empty()) throw UsageError("export: --box is for a store's .ply, .pcd or .vtp");
    const GisFormat format = chosenFormat(*args);
    if (format == GisFormat::Tiles3d && args->georef.empty())
      throw UsageError("export: 3dtiles needs --georef SITE.yaml (a tileset is placed on the globe)");
    std::optional<Georeference> georef;
    if (!args->georef.empty()) {
      georef = readGeoreference(args->georef);
      printGeoreference(*georef, args->georef);
    }
    const GisMap map = readGisMap(args->input);
    for (const std::string& note : map.notes) std::fprintf(stderr, "export: note: %s\n", note.c_str());
    writeGisExport(format, args->out, map.points, map.anomalyOf, map.anomalies, georef ? &*georef : nullptr);
    std::size_t marked = 0;
    for (int id : map.anomalyOf) marked += id != 0;
    std::printf("export: %zu points (%zu anomalies, %zu of their voxels marked) to %s (%s%s)\n", map.points.size(),
                map.anomalies.size(), marked, args->out.c_str(), gisFormatName(format), georef ? "" : ", map frame");
    return 0;
  };
  return c;
}

}  // namespace thermomap::host

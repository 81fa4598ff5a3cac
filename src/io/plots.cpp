// Run pictures through gnuplot (include/qdgrasp/io/plots.hpp).
#include "qdgrasp/io/plots.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>

namespace qdgrasp::io {

namespace fs = std::filesystem;

namespace {

std::string quoted(const fs::path& p) {
  std::string out = "'";
  for (char c : p.string()) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

std::string write_plots(const fs::path& dir, std::span<const CurvePoint> curve,
                        std::span<const pipeline::GraspRecord> records, const geometry::ObjectModel& object,
                        const std::string& title) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
    return "gnuplot not found (apt-get install gnuplot-nox): no pictures";
  }
  const fs::path data = dir / "plots";
  fs::create_directories(data);
  bool has_cvg = false;
  {
    std::ofstream out(data / "curve.dat");
    out << "# valid_evaluations successes success_cells coverage\n";
    for (const auto& p : curve) {
      out << p.evaluations << ' ' << p.successes << ' ' << p.success_cells << ' ';
      if (p.coverage) {
        out << *p.coverage;
        has_cvg = true;
      } else {
        out << "NaN";
      }
      out << '\n';
    }
  }
  std::size_t successes = 0, with_nu = 0;
  {
    std::ofstream out(data / "successes.dat");
    out << "# x y z (mesh frame) fitness nu_degrees\n";
    for (const auto& r : records) {
      if (!r.result.success) continue;
      ++successes;
      const auto p = object.convert_point(r.result.base_pose.translation(), geometry::Frame::Com, geometry::Frame::Mesh);
      const double nu = r.grasp.nu * 180.0 / std::numbers::pi;
      with_nu += std::isfinite(nu) ? 1 : 0;
      out << p.x() << ' ' << p.y() << ' ' << p.z() << ' ' << r.result.fitness << ' ' << (std::isfinite(nu) ? nu : NAN) << '\n';
    }
  }
  {
    std::ofstream out(data / "object.dat");
    const auto& v = object.visual.vertices;
    const Eigen::Index step = std::max<Eigen::Index>(1, v.cols() / 4000);
    for (Eigen::Index i = 0; i < v.cols(); i += step) {
      const geometry::Vector3 p = v.col(i) + object.com_in_mesh;
      out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
    }
  }
  const auto curve_plot = [&](const std::string& term, const std::string& file) {
    std::string s = "set terminal " + term + "\nset output " + quoted(dir / file) + "\n";
    s += "set title \"" + title + "\" noenhanced\nset xlabel 'valid evaluations'\nset key left top\nset grid\n";
    s += "set ylabel 'successful grasps / cells'\n";
    if (has_cvg) s += "set y2label 'coverage cvg(G)'\nset y2tics\nset y2range [0:*]\n";
    s += "plot " + quoted(data / "curve.dat") + " using 1:2 with linespoints title 'successful grasps', '' using 1:3 with linespoints title 'successful cells'";
    if (has_cvg) s += ", '' using 1:4 axes x1y2 with linespoints title 'cvg(G)'";
    return s + "\nunset output\n";
  };
  std::string script = curve_plot("pngcairo size 900,600", "coverage.png") + curve_plot("svg size 900,600", "coverage.svg");
  // Heat map: three orthographic projections of the successful positions, fitness as colour.
  script += "set terminal pngcairo size 1500,520\nset output " + quoted(dir / "heatmap.png") + "\n";
  script += "set multiplot layout 1,3 title \"" + title + ": successful base positions (mesh frame), colour = fitness\" noenhanced\n";
  script += "unset y2tics\nunset y2label\nset size ratio -1\nset palette defined (0 '#3060c0', 1 '#f0a020', 2 '#c02020')\nset cbrange [0:2]\n";
  const char* axes[3][2] = {{"1", "2"}, {"1", "3"}, {"2", "3"}};
  const char* names[3][3] = {{"x (m)", "y (m)", "top view (x-y)"}, {"x (m)", "z (m)", "side view (x-z)"},
                             {"y (m)", "z (m)", "side view (y-z)"}};
  for (int k = 0; k < 3; ++k) {
    script += std::string("set xlabel '") + names[k][0] + "'\nset ylabel '" + names[k][1] + "'\nset title '" +
              names[k][2] + "'\n";
    script += "plot " + quoted(data / "object.dat") + " using " + axes[k][0] + ":" + axes[k][1] +
              " with points pt 7 ps 0.25 lc rgb '#d0d0d0' notitle";
    if (successes > 0) {
      script += ", " + quoted(data / "successes.dat") + " using " + axes[k][0] + ":" + axes[k][1] +
                ":4 with points pt 7 ps 0.6 lc palette notitle";
    }
    script += "\n";
  }
  script += "unset multiplot\nunset output\n";
  // nu histogram (contact-point priors only).
  script += "set terminal pngcairo size 800,500\nset output " + quoted(dir / "nu_hist.png") + "\nset size noratio\n";
  script += "set title \"" + title + ": approach angle of successful grasps\" noenhanced\nset xlabel 'nu (degrees)'\nset ylabel 'grasps'\nset xrange [0:180]\nset style fill solid 0.7\nbin(x) = 5 * floor(x / 5) + 2.5\n";
  if (with_nu > 0) {
    script += "plot " + quoted(data / "successes.dat") + " using (bin($5)):(1.0) smooth freq with boxes lc rgb '#3060c0' title 'successful grasps'\n";
  } else {
    script += "set label 'no nu: the prior has no approach angle' at 30, 0.5\nplot [0:180][0:1] NaN notitle\n";
  }
  script += "unset output\n";
  std::ofstream(data / "plots.gp") << script;
  const std::string command = "gnuplot " + quoted(data / "plots.gp") + " > " + quoted(data / "gnuplot.log") + " 2>&1";
  if (std::system(command.c_str()) != 0) return "gnuplot failed, see " + (data / "gnuplot.log").string();
  return {};
}

}  // namespace qdgrasp::io

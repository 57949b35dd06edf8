#include <muParser.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "trackstation/core/trajectory.hpp"

namespace ts::core {
namespace {
void require_positive(double value, const char* what) {
  if (!std::isfinite(value) || value <= 0.0)
    throw std::invalid_argument(std::string(what) + " must be a finite number > 0");
}
void require_finite(double value, const char* what) {
  if (!std::isfinite(value)) throw std::invalid_argument(std::string(what) + " is not a finite number");
}
}  // namespace

// ---------------------------------------------------------------------------------------------
CircleCurve::CircleCurve(double cx_m, double cy_m, double radius_m, double rate_radps, double phase_rad,
                         double duration_s)
    : cx_(cx_m), cy_(cy_m), r_(radius_m), rate_(rate_radps), phase_(phase_rad), duration_s_(duration_s) {
  require_finite(cx_m, "circle center_x_m");
  require_finite(cy_m, "circle center_y_m");
  require_positive(radius_m, "circle radius_m");
  require_finite(rate_radps, "circle rate_radps");
  if (rate_radps == 0.0) throw std::invalid_argument("circle rate_radps must not be 0");
  require_finite(phase_rad, "circle phase_rad");
  require_positive(duration_s, "circle duration_s");
}

CurvePoint CircleCurve::evaluate(double t_s) const {
  const double a = phase_ + rate_ * t_s;
  const double c = std::cos(a), s = std::sin(a);
  return {cx_ + r_ * c,           cy_ + r_ * s, -r_ * rate_ * s, r_ * rate_ * c, -r_ * rate_ * rate_ * c,
          -r_ * rate_ * rate_ * s};
}

std::string CircleCurve::describe() const {
  return "circle";
}

// ---------------------------------------------------------------------------------------------
LissajousCurve::LissajousCurve(double cx_m, double cy_m, double ax_m, double ay_m, double fx_radps,
                               double fy_radps, double duration_s)
    : cx_(cx_m), cy_(cy_m), ax_(ax_m), ay_(ay_m), fx_(fx_radps), fy_(fy_radps), duration_s_(duration_s) {
  for (double v : {cx_m, cy_m, ax_m, ay_m, fx_radps, fy_radps}) require_finite(v, "lissajous parameter");
  require_positive(duration_s, "lissajous duration_s");
  if (ax_m == 0.0 && ay_m == 0.0) throw std::invalid_argument("lissajous needs a non-zero ax_m or ay_m");
}

CurvePoint LissajousCurve::evaluate(double t_s) const {
  const double sx = std::sin(fx_ * t_s), cxv = std::cos(fx_ * t_s);
  const double sy = std::sin(fy_ * t_s), cyv = std::cos(fy_ * t_s);
  return {cx_ + ax_ * sx,  cy_ + ay_ * sy,        ax_ * fx_ * cxv,
          ay_ * fy_ * cyv, -ax_ * fx_ * fx_ * sx, -ay_ * fy_ * fy_ * sy};
}

std::string LissajousCurve::describe() const {
  return "lissajous";
}

// ---------------------------------------------------------------------------------------------
struct ExpressionCurve::Impl {
  std::string x_text, y_text;
  mutable double t{0};
  mu::Parser x, y;
};

namespace {
void define(mu::Parser& parser, const std::string& text, double* t, const char* which) {
  try {
    parser.DefineVar(_T("t"), t);
    parser.DefineConst(_T("pi"), std::numbers::pi);
    parser.SetExpr(text);
    parser.Eval();  // compiles; reports syntax errors and unknown names now
  } catch (const mu::Parser::exception_type& e) {
    std::ostringstream msg;
    msg << which << " expression '" << text << "': " << e.GetMsg() << " (at character " << (e.GetPos() + 1)
        << ")";
    throw std::invalid_argument(msg.str());
  }
}
}  // namespace

ExpressionCurve::ExpressionCurve(std::string x_expression, std::string y_expression, double t_start_s,
                                 double t_end_s)
    : impl_(std::make_unique<Impl>()), t0_(t_start_s), t1_(t_end_s) {
  require_finite(t_start_s, "expression t_start_s");
  require_finite(t_end_s, "expression t_end_s");
  if (!(t_end_s > t_start_s))
    throw std::invalid_argument("expression t_end_s must be greater than t_start_s");
  impl_->x_text = std::move(x_expression);
  impl_->y_text = std::move(y_expression);
  define(impl_->x, impl_->x_text, &impl_->t, "x");
  define(impl_->y, impl_->y_text, &impl_->t, "y");
  const CurvePoint p = evaluate(t_start_s);
  for (double v : {p.x_m, p.y_m, p.dx_mps, p.dy_mps, p.ddx_mps2, p.ddy_mps2})
    if (!std::isfinite(v)) throw std::invalid_argument("expression is not finite at t_start_s");
}

ExpressionCurve::~ExpressionCurve() = default;

CurvePoint ExpressionCurve::evaluate(double t_s) const {
  // Five-point central stencils, step h = kDerivativeStep_s:
  //   f'  = (-f(t+2h) + 8 f(t+h) - 8 f(t-h) + f(t-2h)) / (12 h)          truncation O(h^4)
  //   f'' = (-f(t+2h) + 16 f(t+h) - 30 f(t) + 16 f(t-h) - f(t-2h)) / (12 h^2)
  const double h = kDerivativeStep_s;
  double fx[5], fy[5];
  for (int i = 0; i < 5; ++i) {
    impl_->t = t_s + (i - 2) * h;
    fx[i] = impl_->x.Eval();
    fy[i] = impl_->y.Eval();
  }
  auto d1 = [h](const double* f) { return (-f[4] + 8.0 * f[3] - 8.0 * f[1] + f[0]) / (12.0 * h); };
  auto d2 = [h](const double* f) {
    return (-f[4] + 16.0 * f[3] - 30.0 * f[2] + 16.0 * f[1] - f[0]) / (12.0 * h * h);
  };
  return {fx[2], fy[2], d1(fx), d1(fy), d2(fx), d2(fy)};
}

std::string ExpressionCurve::describe() const {
  return "expression";
}

// ---------------------------------------------------------------------------------------------
namespace {
/// Cubic spline second derivatives at the knots (Thomas algorithm), with "parabolic runout" end
/// conditions m_0 = m_1 and m_{n-1} = m_{n-2}: the end intervals are parabolas, so a curved path
/// keeps its curvature at the ends (a natural spline would force it to zero there).
std::vector<double> spline_second_derivatives(const std::vector<TableRow>& rows, double TableRow::*value) {
  const std::size_t n = rows.size();
  std::vector<double> m(n, 0.0), c(n, 0.0), d(n, 0.0);
  if (n < 3) return m;
  // Interior equations: h_{i-1} m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_i m_{i+1} = 6 (slope_i - slope_{i-1})
  std::vector<double> a(n), b(n), cc(n), r(n);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double h0 = rows[i].t_s - rows[i - 1].t_s;
    const double h1 = rows[i + 1].t_s - rows[i].t_s;
    a[i] = h0;
    b[i] = 2.0 * (h0 + h1);
    cc[i] = h1;
    r[i] = 6.0 * ((rows[i + 1].*value - rows[i].*value) / h1 - (rows[i].*value - rows[i - 1].*value) / h0);
  }
  b[1] += rows[1].t_s - rows[0].t_s;              // m_0 = m_1 folded into the first equation
  b[n - 2] += rows[n - 1].t_s - rows[n - 2].t_s;  // m_{n-1} = m_{n-2} into the last
  // Forward sweep over i = 1..n-2; the end values follow from the runout conditions.
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double denom = b[i] - (i > 1 ? a[i] * c[i - 1] : 0.0);
    c[i] = cc[i] / denom;
    d[i] = (r[i] - (i > 1 ? a[i] * d[i - 1] : 0.0)) / denom;
  }
  for (std::size_t i = n - 2; i >= 1; --i) {
    m[i] = d[i] - c[i] * m[i + 1];
    if (i == 1) break;
  }
  m[0] = m[1];
  m[n - 1] = m[n - 2];
  return m;
}
}  // namespace

TableCurve::TableCurve(std::vector<TableRow> rows, bool has_derivatives)
    : rows_(std::move(rows)), has_derivatives_(has_derivatives) {
  if (rows_.size() < 3) throw std::invalid_argument("a table needs at least 3 rows");
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    const TableRow& r = rows_[i];
    for (double v : {r.t_s, r.x_m, r.y_m, r.dx_mps, r.dy_mps, r.ddx_mps2, r.ddy_mps2})
      if (!std::isfinite(v)) throw std::invalid_argument("table row " + std::to_string(i) + " is not finite");
    if (i > 0 && !(r.t_s > rows_[i - 1].t_s))
      throw std::invalid_argument("table row " + std::to_string(i) + ": t must increase");
  }
  if (!has_derivatives_) {
    mx_ = spline_second_derivatives(rows_, &TableRow::x_m);
    my_ = spline_second_derivatives(rows_, &TableRow::y_m);
  }
}

CurvePoint TableCurve::evaluate(double t_s) const {
  const double t = std::clamp(t_s, rows_.front().t_s, rows_.back().t_s);
  auto it =
      std::upper_bound(rows_.begin(), rows_.end(), t, [](double v, const TableRow& r) { return v < r.t_s; });
  std::size_t i = static_cast<std::size_t>(std::distance(rows_.begin(), it));
  i = std::clamp<std::size_t>(i == 0 ? 0 : i - 1, 0, rows_.size() - 2);
  const TableRow& p0 = rows_[i];
  const TableRow& p1 = rows_[i + 1];
  const double h = p1.t_s - p0.t_s;
  CurvePoint out;
  if (!has_derivatives_) {
    // Cubic spline on [t_i, t_{i+1}] from values and second derivatives m.
    auto eval = [&](double y0, double y1, double m0, double m1, double& f, double& df, double& ddf) {
      const double A = (p1.t_s - t) / h, B = (t - p0.t_s) / h;
      f = A * y0 + B * y1 + ((A * A * A - A) * m0 + (B * B * B - B) * m1) * h * h / 6.0;
      df = (y1 - y0) / h - (3.0 * A * A - 1.0) / 6.0 * h * m0 + (3.0 * B * B - 1.0) / 6.0 * h * m1;
      ddf = A * m0 + B * m1;
    };
    eval(p0.x_m, p1.x_m, mx_[i], mx_[i + 1], out.x_m, out.dx_mps, out.ddx_mps2);
    eval(p0.y_m, p1.y_m, my_[i], my_[i + 1], out.y_m, out.dy_mps, out.ddy_mps2);
    return out;
  }
  // Quintic Hermite: matches value, first and second derivative at both ends.
  const double s = (t - p0.t_s) / h;
  const double s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
  const double H0 = 1 - 10 * s3 + 15 * s4 - 6 * s5, H1 = s - 6 * s3 + 8 * s4 - 3 * s5;
  const double H2 = 0.5 * (s2 - 3 * s3 + 3 * s4 - s5), H3 = 0.5 * (s3 - 2 * s4 + s5);
  const double H4 = -4 * s3 + 7 * s4 - 3 * s5, H5 = 10 * s3 - 15 * s4 + 6 * s5;
  const double dH0 = -30 * s2 + 60 * s3 - 30 * s4, dH1 = 1 - 18 * s2 + 32 * s3 - 15 * s4;
  const double dH2 = 0.5 * (2 * s - 9 * s2 + 12 * s3 - 5 * s4), dH3 = 0.5 * (3 * s2 - 8 * s3 + 5 * s4);
  const double dH4 = -12 * s2 + 28 * s3 - 15 * s4, dH5 = 30 * s2 - 60 * s3 + 30 * s4;
  const double ddH0 = -60 * s + 180 * s2 - 120 * s3, ddH1 = -36 * s + 96 * s2 - 60 * s3;
  const double ddH2 = 0.5 * (2 - 18 * s + 36 * s2 - 20 * s3), ddH3 = 0.5 * (6 * s - 24 * s2 + 20 * s3);
  const double ddH4 = -24 * s + 84 * s2 - 60 * s3, ddH5 = 60 * s - 180 * s2 + 120 * s3;
  auto eval = [&](double f0, double d0, double a0, double f1, double d1, double a1, double& f, double& df,
                  double& ddf) {
    f = H0 * f0 + H1 * h * d0 + H2 * h * h * a0 + H3 * h * h * a1 + H4 * h * d1 + H5 * f1;
    df = (dH0 * f0 + dH1 * h * d0 + dH2 * h * h * a0 + dH3 * h * h * a1 + dH4 * h * d1 + dH5 * f1) / h;
    ddf = (ddH0 * f0 + ddH1 * h * d0 + ddH2 * h * h * a0 + ddH3 * h * h * a1 + ddH4 * h * d1 + ddH5 * f1) /
          (h * h);
  };
  eval(p0.x_m, p0.dx_mps, p0.ddx_mps2, p1.x_m, p1.dx_mps, p1.ddx_mps2, out.x_m, out.dx_mps, out.ddx_mps2);
  eval(p0.y_m, p0.dy_mps, p0.ddy_mps2, p1.y_m, p1.dy_mps, p1.ddy_mps2, out.y_m, out.dy_mps, out.ddy_mps2);
  return out;
}

std::string TableCurve::describe() const {
  return "table";
}

}  // namespace ts::core

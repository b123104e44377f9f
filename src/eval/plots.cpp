#include "kdes/eval/plots.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "kdes/frames/png_codec.h"

namespace kdes::eval {
namespace fs = std::filesystem;
namespace {

const cv::Scalar kBlack(0, 0, 0), kGrey(200, 200, 200), kWhite(255, 255, 255);
const cv::Scalar kPalette[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214},
                               {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127}};

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = 0.45, const cv::Scalar& c = kBlack,
          int thickness = 1) {
  cv::putText(img, s, at, cv::FONT_HERSHEY_SIMPLEX, scale, c, thickness, cv::LINE_AA);
}

int textWidth(const std::string& s, double scale = 0.45) {
  int base = 0;
  return cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base).width;
}

std::string fmt(double v, int prec) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", prec, v);
  return buf;
}

void writePng(const std::string& path, const cv::Mat& img) {
  const std::vector<unsigned char> bytes = frames::encodePng(img);
  io::writeFileAtomically(path, std::string(bytes.begin(), bytes.end()));
}

}  // namespace

void writeConfusionPng(const std::string& path, const Confusion& c, const std::string& title) {
  const int n = static_cast<int>(c.classes.size());
  if (n == 0) throw std::invalid_argument(path + ": empty confusion matrix");
  int label_w = 0;
  for (const auto& s : c.classes) label_w = std::max(label_w, textWidth(s));
  const int cell = std::clamp(600 / n, 8, 60);
  const int left = label_w + 20, top = 60 + label_w, size = cell * n;
  cv::Mat img(top + size + 40, left + size + 30, CV_8UC3, kWhite);
  text(img, title, {10, 25}, 0.6, kBlack, 1);
  for (int i = 0; i < n; ++i) {
    const int row_sum = c.counts.row(i).sum();
    for (int j = 0; j < n; ++j) {
      const double frac = row_sum > 0 ? static_cast<double>(c.counts(i, j)) / row_sum : 0.0;
      const int v = static_cast<int>(255 * (1.0 - frac));
      const cv::Rect r(left + j * cell, top + i * cell, cell, cell);
      cv::rectangle(img, r, cv::Scalar(255, v, v), cv::FILLED);  // white -> blue
      cv::rectangle(img, r, kGrey, 1);
      if (cell >= 28 && c.counts(i, j) > 0)
        text(img, std::to_string(c.counts(i, j)), {r.x + 3, r.y + cell / 2 + 5}, 0.4, frac > 0.5 ? kWhite : kBlack);
    }
    text(img, c.classes[i], {left - 8 - textWidth(c.classes[i]), top + i * cell + cell / 2 + 5});
  }
  // Column labels, rotated: draw on a transposed canvas.
  cv::Mat header(label_w + 10, size, CV_8UC3, kWhite);
  cv::Mat rot;
  cv::rotate(header, rot, cv::ROTATE_90_CLOCKWISE);  // size x (label_w+10)
  for (int j = 0; j < n; ++j) text(rot, c.classes[j], {5, j * cell + cell / 2 + 5});
  cv::rotate(rot, header, cv::ROTATE_90_COUNTERCLOCKWISE);
  header.copyTo(img(cv::Rect(left, top - label_w - 10, size, label_w + 10)));
  text(img, "predicted", {left + size / 2 - 30, top - label_w - 14}, 0.45);
  text(img, "accuracy " + fmt(100 * c.accuracy(), 1) + " %  (rows: true class)", {10, top + size + 28}, 0.45);
  writePng(path, img);
}

void writeLinePlotPng(const std::string& path, const std::string& title, const std::string& x_label,
                      const std::string& y_label, const std::vector<Series>& series, double y_min, double y_max,
                      const std::vector<std::string>& x_labels) {
  if (series.empty()) throw std::invalid_argument(path + ": no series to plot");
  double x_lo = 1e300, x_hi = -1e300, lo = 1e300, hi = -1e300;
  for (const auto& s : series)
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      x_lo = std::min(x_lo, s.x[i]);
      x_hi = std::max(x_hi, s.x[i]);
      const double e = s.err.empty() ? 0 : s.err[i];
      lo = std::min(lo, s.y[i] - e);
      hi = std::max(hi, s.y[i] + e);
    }
  if (y_max > y_min) {
    lo = y_min;
    hi = y_max;
  }
  if (!(hi > lo)) hi = lo + 1;
  if (!(x_hi > x_lo)) x_hi = x_lo + 1;
  const int W = 720, H = 460, L = 70, R = 170, T = 45, B = 60;
  cv::Mat img(H, W, CV_8UC3, kWhite);
  const auto px = [&](double x) { return L + static_cast<int>((x - x_lo) / (x_hi - x_lo) * (W - L - R)); };
  const auto py = [&](double y) { return H - B - static_cast<int>((y - lo) / (hi - lo) * (H - T - B)); };
  text(img, title, {10, 25}, 0.6);
  for (int k = 0; k <= 5; ++k) {
    const double y = lo + (hi - lo) * k / 5;
    cv::line(img, {L, py(y)}, {W - R, py(y)}, kGrey, 1);
    text(img, fmt(y, hi - lo < 5 ? 2 : 0), {L - 45, py(y) + 5}, 0.4);
  }
  const auto& xs = series.front().x;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const std::string lab = i < x_labels.size() ? x_labels[i] : fmt(xs[i], std::floor(xs[i]) == xs[i] ? 0 : 2);
    if (xs.size() <= 25 || i % (xs.size() / 20 + 1) == 0) text(img, lab, {px(xs[i]) - textWidth(lab, 0.4) / 2, H - B + 18}, 0.4);
  }
  cv::rectangle(img, {L, T}, {W - R, H - B}, kBlack, 1);
  text(img, x_label, {L + (W - L - R) / 2 - textWidth(x_label) / 2, H - 15});
  text(img, y_label, {5, T - 8}, 0.45);
  for (std::size_t k = 0; k < series.size(); ++k) {
    const auto& s = series[k];
    const cv::Scalar col = kPalette[k % 8];
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const cv::Point p(px(s.x[i]), py(s.y[i]));
      if (i > 0) cv::line(img, {px(s.x[i - 1]), py(s.y[i - 1])}, p, col, 2, cv::LINE_AA);
      cv::circle(img, p, 3, col, cv::FILLED, cv::LINE_AA);
      if (!s.err.empty() && s.err[i] > 0) {
        cv::line(img, {p.x, py(s.y[i] - s.err[i])}, {p.x, py(s.y[i] + s.err[i])}, col, 1);
      }
    }
    cv::line(img, {W - R + 10, T + 15 + 20 * static_cast<int>(k)}, {W - R + 30, T + 15 + 20 * static_cast<int>(k)}, col, 2);
    text(img, s.name, {W - R + 35, T + 20 + 20 * static_cast<int>(k)}, 0.4);
  }
  writePng(path, img);
}

}  // namespace kdes::eval

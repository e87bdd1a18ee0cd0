#include "core/contour/preprocessing.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace divitor::contour {

std::vector<float> preprocessSlice(const float* values, int width, int height, const Preprocessing& p) {
  cv::Mat src(height, width, CV_32F, const_cast<float*>(values));
  cv::Mat img;
  src.convertTo(img, CV_32F, p.contrast, p.brightness);
  if (p.smoothingSigma > 0) cv::GaussianBlur(img, img, cv::Size(0, 0), p.smoothingSigma, p.smoothingSigma, cv::BORDER_REPLICATE);
  if (p.rotationDegrees != 0.0) {
    double lo = 0, hi = 0;
    cv::minMaxLoc(img, &lo, &hi);
    const cv::Point2f centre(static_cast<float>(width - 1) / 2.0f, static_cast<float>(height - 1) / 2.0f);
    const cv::Mat m = cv::getRotationMatrix2D(centre, p.rotationDegrees, 1.0);
    cv::Mat rotated;
    cv::warpAffine(img, rotated, m, img.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(lo));
    img = rotated;
  }
  std::vector<float> out(static_cast<size_t>(width) * static_cast<size_t>(height));
  cv::Mat(height, width, CV_32F, out.data()) += img;  // copy (out starts at zero)
  return out;
}

}  // namespace divitor::contour

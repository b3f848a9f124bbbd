#include "capture/keying/mask_cleanup.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstring>

namespace hullcap::keying {

namespace {
using Run = CleanupScratch::Run;

int Find(std::vector<int>& parent, int i) {
  int root = i;
  while (parent[root] != root) root = parent[root];
  while (parent[i] != root) {
    const int next = parent[i];
    parent[i] = root;
    i = next;
  }
  return root;
}

void Unite(std::vector<int>& parent, int a, int b) {
  a = Find(parent, a);
  b = Find(parent, b);
  if (a == b) return;
  if (a < b)
    parent[b] = a;
  else
    parent[a] = b;
}

// Appends the runs of nonzero bytes of one row, skipping empty stretches 8 bytes at a time.
void RowRuns(const std::uint8_t* p, int width, int y, std::vector<Run>* runs) {
  int x = 0;
  while (x < width) {
    while (x + 8 <= width) {
      std::uint64_t w;
      std::memcpy(&w, p + x, 8);
      if (w != 0) break;
      x += 8;
    }
    while (x < width && p[x] == 0) ++x;
    if (x >= width) break;
    const int x0 = x;
    while (x + 8 <= width) {
      std::uint64_t w;
      std::memcpy(&w, p + x, 8);
      // All eight bytes nonzero?
      const std::uint64_t zero_byte = (w - 0x0101010101010101ull) & ~w & 0x8080808080808080ull;
      if (zero_byte != 0) break;
      x += 8;
    }
    while (x < width && p[x] != 0) ++x;
    runs->push_back({x0, x - 1, y});
  }
}

// Unites runs of consecutive rows that touch: 8-connectivity when diagonal = 1, 4 when 0.
void LinkRows(const std::vector<Run>& runs, const std::vector<int>& row_start, int height, int diagonal,
              std::vector<int>* parent) {
  parent->resize(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) (*parent)[i] = int(i);
  for (int y = 1; y < height; ++y) {
    int j = row_start[y - 1];
    const int pend = row_start[y];
    for (int i = row_start[y]; i < row_start[y + 1]; ++i) {
      const Run& c = runs[i];
      while (j < pend && runs[j].x1 + diagonal < c.x0) ++j;
      for (int k = j; k < pend && runs[k].x0 <= c.x1 + diagonal; ++k) Unite(*parent, i, k);
    }
  }
}
}  // namespace

CleanupStats CleanupMask(const cv::Mat& raw_in, const CleanupOptions& o, cv::Mat* out, CleanupScratch* scratch) {
  CV_Assert(raw_in.type() == CV_8UC1);
  CleanupScratch local;
  CleanupScratch& s = scratch ? *scratch : local;
  const int width = raw_in.cols, height = raw_in.rows;
  const long image_area = long(width) * height;
  CleanupStats st;

  const cv::Mat* raw = &raw_in;
  if (o.open_radius > 0 || o.close_radius > 0) {
    raw_in.copyTo(s.morph);
    // Outside the image is background: constant-zero border for both operations.
    if (o.open_radius > 0) {
      const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * o.open_radius + 1, 2 * o.open_radius + 1});
      cv::morphologyEx(s.morph, s.morph, cv::MORPH_OPEN, k, {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    }
    if (o.close_radius > 0) {
      const cv::Mat k =
          cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * o.close_radius + 1, 2 * o.close_radius + 1});
      cv::morphologyEx(s.morph, s.morph, cv::MORPH_CLOSE, k, {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    }
    raw = &s.morph;
  }

  // Foreground runs and their 8-connected components.
  s.runs.clear();
  s.row_start.assign(height + 1, 0);
  for (int y = 0; y < height; ++y) {
    s.row_start[y] = int(s.runs.size());
    RowRuns(raw->ptr<std::uint8_t>(y), width, y, &s.runs);
  }
  s.row_start[height] = int(s.runs.size());
  LinkRows(s.runs, s.row_start, height, 1, &s.parent);
  const int n = int(s.runs.size());
  s.area.assign(n, 0);
  for (int i = 0; i < n; ++i) s.area[Find(s.parent, i)] += s.runs[i].x1 - s.runs[i].x0 + 1;
  for (int i = 0; i < n; ++i) st.raw_foreground_pixels += s.runs[i].x1 - s.runs[i].x0 + 1;
  long largest = 0;
  for (int i = 0; i < n; ++i)
    if (s.parent[i] == i) {
      ++st.components_found;
      largest = std::max(largest, s.area[i]);
    }
  const long keep_min = std::max<long>({1, long(o.min_component_fraction * double(image_area)),
                                        long(o.min_component_of_largest * double(largest))});
  for (int i = 0; i < n; ++i)
    if (s.parent[i] == i && s.area[i] >= keep_min) {
      ++st.components_kept;
      st.largest_component = std::max<long>(st.largest_component, s.area[i]);
    }

  // Kept runs, compacted in place (rows stay in order).
  {
    int w = 0;
    std::vector<int> new_start(height + 1, 0);
    for (int y = 0; y < height; ++y) {
      new_start[y] = w;
      for (int i = s.row_start[y]; i < s.row_start[y + 1]; ++i) {
        const long a = s.area[Find(s.parent, i)];
        if (a >= keep_min) {
          s.runs[w++] = s.runs[i];
        } else {
          st.pixels_removed += s.runs[i].x1 - s.runs[i].x0 + 1;
        }
      }
    }
    new_start[height] = w;
    s.runs.resize(w);
    s.row_start.swap(new_start);
  }

  // Background runs (the gaps between kept runs) and their 4-connected components.
  s.bg_runs.clear();
  s.bg_row_start.assign(height + 1, 0);
  for (int y = 0; y < height; ++y) {
    s.bg_row_start[y] = int(s.bg_runs.size());
    int x = 0;
    for (int i = s.row_start[y]; i < s.row_start[y + 1]; ++i) {
      if (s.runs[i].x0 > x) s.bg_runs.push_back({x, s.runs[i].x0 - 1, y});
      x = s.runs[i].x1 + 1;
    }
    if (x < width) s.bg_runs.push_back({x, width - 1, y});
  }
  s.bg_row_start[height] = int(s.bg_runs.size());
  const long max_hole = long(o.max_hole_fraction * double(image_area));
  const int nb = int(s.bg_runs.size());
  if (max_hole > 0) {
    LinkRows(s.bg_runs, s.bg_row_start, height, 0, &s.parent);
    s.area.assign(nb, 0);
    s.flag.assign(nb, 0);  // 1 = touches the image border
    for (int i = 0; i < nb; ++i) {
      const Run& r = s.bg_runs[i];
      const int root = Find(s.parent, i);
      s.area[root] += r.x1 - r.x0 + 1;
      if (r.x0 == 0 || r.x1 == width - 1 || r.y == 0 || r.y == height - 1) s.flag[root] = 1;
    }
    for (int i = 0; i < nb; ++i)
      if (s.parent[i] == i && !s.flag[i] && s.area[i] <= max_hole) {
        ++st.holes_filled;
        st.pixels_filled += s.area[i];
      }
  }

  // Write the result.
  if (out->data != raw_in.data || out->size() != raw_in.size() || out->type() != CV_8UC1)
    out->create(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y) {
    std::uint8_t* row = out->ptr<std::uint8_t>(y);
    std::memset(row, 0, width);
    for (int i = s.row_start[y]; i < s.row_start[y + 1]; ++i) {
      const Run& r = s.runs[i];
      std::memset(row + r.x0, 255, r.x1 - r.x0 + 1);
      st.foreground_pixels += r.x1 - r.x0 + 1;
      if (r.x0 == 0 || r.x1 == width - 1 || y == 0 || y == height - 1) st.touches_border = true;
    }
    if (max_hole > 0)
      for (int i = s.bg_row_start[y]; i < s.bg_row_start[y + 1]; ++i) {
        const int root = Find(s.parent, i);
        if (!s.flag[root] && s.area[root] <= max_hole) {
          const Run& r = s.bg_runs[i];
          std::memset(row + r.x0, 255, r.x1 - r.x0 + 1);
          st.foreground_pixels += r.x1 - r.x0 + 1;
        }
      }
  }
  return st;
}

cv::Mat MakeTrimap(const cv::Mat& mask, int radius) {
  CV_Assert(mask.type() == CV_8UC1);
  cv::Mat fg = mask != 0;
  if (radius <= 0) return fg;
  const cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * radius + 1, 2 * radius + 1});
  cv::Mat inner, outer;
  cv::erode(fg, inner, k, {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::dilate(fg, outer, k, {-1, -1}, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  cv::Mat trimap(mask.size(), CV_8UC1, cv::Scalar(0));
  trimap.setTo(128, outer);
  trimap.setTo(255, inner);
  return trimap;
}

}  // namespace hullcap::keying

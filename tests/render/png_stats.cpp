// Pixel statistics of a heatmap PNG, read back with VTK's own PNG reader, for
// tests/render/heatmap_test.sh. Usage: ft_png_stats FILE [X0 Y0 X1 Y1]
// (a box in pixels, origin top left, X1/Y1 exclusive; default the whole
// image). Prints key=value lines:
//   width, height            the image size
//   face                     pixels in the box that are not the background
//   hot                      pixels in the box of the colour map's top (red)
//   cold                     pixels in the box of its bottom (blue)
//   grey                     light grey pixels (vertices outside the mask)
//   colours                  distinct RGB values in the box
//   face_cx face_cy hot_cx hot_cy   centroids (-1 when there is no such pixel)
#include <vtkImageData.h>
#include <vtkPNGReader.h>
#include <vtkSmartPointer.h>

#include <cstdio>
#include <cstdlib>
#include <set>

int main(int argc, char** argv) {
  if (argc != 2 && argc != 6) {
    std::fprintf(stderr, "usage: ft_png_stats FILE [X0 Y0 X1 Y1]\n");
    return 2;
  }
  auto reader = vtkSmartPointer<vtkPNGReader>::New();
  if (!reader->CanReadFile(argv[1])) {
    std::fprintf(stderr, "%s: not a PNG file\n", argv[1]);
    return 1;
  }
  reader->SetFileName(argv[1]);
  reader->Update();
  vtkImageData* img = reader->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  const int w = dims[0], h = dims[1], nc = img->GetNumberOfScalarComponents();
  if (nc < 3 || img->GetScalarType() != VTK_UNSIGNED_CHAR) {
    std::fprintf(stderr, "%s: expected 8-bit RGB\n", argv[1]);
    return 1;
  }
  int x0 = 0, y0 = 0, x1 = w, y1 = h;
  if (argc == 6) x0 = std::atoi(argv[2]), y0 = std::atoi(argv[3]), x1 = std::atoi(argv[4]), y1 = std::atoi(argv[5]);
  const auto* px = static_cast<const unsigned char*>(img->GetScalarPointer());
  // The renderer's flat background, taken from the bottom-right corner
  // (outside the face viewport and below the colour bar).
  const unsigned char* bg = px + size_t(0 * w + (w - 1)) * nc;
  long face = 0, hot = 0, cold = 0, grey = 0;
  double fx = 0, fy = 0, hx = 0, hy = 0;
  std::set<unsigned> colours;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      // VTK's rows run bottom-up; the box is given top-down.
      const unsigned char* p = px + (size_t(h - 1 - y) * w + x) * nc;
      const int r = p[0], g = p[1], b = p[2];
      colours.insert(unsigned(r) << 16 | unsigned(g) << 8 | unsigned(b));
      if (std::abs(r - bg[0]) + std::abs(g - bg[1]) + std::abs(b - bg[2]) <= 6) continue;
      ++face;
      fx += x, fy += y;
      if (r > 120 && r > 2.2 * g && r > 2.2 * b) {
        ++hot;
        hx += x, hy += y;
      }
      if (b > 90 && b > r + 60 && b > g + 20) ++cold;
      if (r > 120 && std::abs(r - g) < 12 && std::abs(g - b) < 12) ++grey;
    }
  std::printf("width=%d\nheight=%d\nface=%ld\nhot=%ld\ncold=%ld\ngrey=%ld\ncolours=%zu\n", w, h, face, hot, cold,
              grey, colours.size());
  std::printf("face_cx=%.0f\nface_cy=%.0f\nhot_cx=%.0f\nhot_cy=%.0f\n", face ? fx / face : -1, face ? fy / face : -1,
              hot ? hx / hot : -1, hot ? hy / hot : -1);
  return 0;
}

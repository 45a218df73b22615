/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-plot.h: line and scatter plots into RGB24 images, written as PNG (th-db-png),
 * for th-eval and th-train. Text uses th-db-png's 3x5 font; '.' is drawn here. */
#pragma once

#include <glib.h>

G_BEGIN_DECLS

typedef struct {
  guint8 *rgb;
  guint width, height;
} ThCanvas;

/* A plot area: the pixel box and the data range it shows. */
typedef struct {
  int x0, y0, x1, y1;
  double xmin, xmax, ymin, ymax;
} ThPlotArea;

ThCanvas *th_canvas_new (guint width, guint height);
void th_canvas_free (ThCanvas *c);
G_DEFINE_AUTOPTR_CLEANUP_FUNC (ThCanvas, th_canvas_free)

void th_canvas_line (ThCanvas *c, int x0, int y0, int x1, int y1, const guint8 color[3]);
void th_canvas_box (ThCanvas *c, int x, int y, int w, int h, const guint8 color[3]);
/* TEXT: A-Z (a-z as capitals), 0-9, '_', '-', ' ', '.', '+'. */
void th_canvas_text (ThCanvas *c, int x, int y, guint scale, const char *text, const guint8 color[3]);
guint th_canvas_text_width (const char *text, guint scale);
gboolean th_canvas_write_png (const ThCanvas *c, const char *path, GError **error);

/* Widens the range a little (and makes an empty one non-empty). */
void th_plot_area_pad (ThPlotArea *a, double fraction);
/* Frame, four ticks per axis with their values, the axis names and a title above. */
void th_plot_axes (ThCanvas *c, const ThPlotArea *a, const char *xlabel, const char *ylabel,
                   const char *title);
void th_plot_map (const ThPlotArea *a, double x, double y, int *px, int *py);
void th_plot_polyline (ThCanvas *c, const ThPlotArea *a, const double *x, const double *y, guint n,
                       const guint8 color[3]);
/* A filled square of 2 R + 1 pixels at (x, y). */
void th_plot_point (ThCanvas *c, const ThPlotArea *a, double x, double y, int r, const guint8 color[3]);

G_END_DECLS

/* SPDX-License-Identifier: LGPL-2.1-or-later */
/* th-plot.c: see th-plot.h. */
#include "th-plot.h"
#include "th-db-png.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

ThCanvas *
th_canvas_new (guint width, guint height)
{
  ThCanvas *c = g_new0 (ThCanvas, 1);
  c->width = width;
  c->height = height;
  c->rgb = g_malloc ((gsize) 3 * width * height);
  memset (c->rgb, 255, (gsize) 3 * width * height);
  return c;
}

void
th_canvas_free (ThCanvas *c)
{
  if (!c)
    return;
  g_free (c->rgb);
  g_free (c);
}

static inline void
put (ThCanvas *c, int x, int y, const guint8 color[3])
{
  guint8 *p;
  if (x < 0 || y < 0 || x >= (int) c->width || y >= (int) c->height)
    return;
  p = c->rgb + 3 * ((gsize) y * c->width + x);
  p[0] = color[0];
  p[1] = color[1];
  p[2] = color[2];
}

void
th_canvas_line (ThCanvas *c, int x0, int y0, int x1, int y1, const guint8 color[3])
{
  /* Bresenham */
  int dx = ABS (x1 - x0), sx = x0 < x1 ? 1 : -1;
  int dy = -ABS (y1 - y0), sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  for (;;) {
    int e2;
    put (c, x0, y0, color);
    if (x0 == x1 && y0 == y1)
      break;
    e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x0 += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y0 += sy;
    }
  }
}

void
th_canvas_box (ThCanvas *c, int x, int y, int w, int h, const guint8 color[3])
{
  for (int j = y; j < y + h; j++)
    for (int i = x; i < x + w; i++)
      put (c, i, j, color);
}

/* The font's width of one character at SCALE: 3 pixels and a gap. */
#define CHAR_W(scale) (4 * (int) (scale))

void
th_canvas_text (ThCanvas *c, int x, int y, guint scale, const char *text, const guint8 color[3])
{
  for (const char *s = text; *s; s++) {
    if (*s == '.') {
      th_canvas_box (c, x + (int) scale, y + 4 * (int) scale, scale, scale, color);
    } else if (*s == '+') {
      th_canvas_box (c, x, y + 2 * (int) scale, 3 * scale, scale, color);
      th_canvas_box (c, x + (int) scale, y + (int) scale, scale, 3 * scale, color);
    } else {
      char one[2] = { *s, 0 };
      th_db_draw_text (c->rgb, c->width, c->height, x, y, scale, one, color);
    }
    x += CHAR_W (scale);
  }
}

guint
th_canvas_text_width (const char *text, guint scale)
{
  guint n = strlen (text);
  return n ? n * CHAR_W (scale) - scale : 0;
}

gboolean
th_canvas_write_png (const ThCanvas *c, const char *path, GError **error)
{
  return th_db_png_write (path, c->rgb, c->width, c->height, error);
}

void
th_plot_area_pad (ThPlotArea *a, double fraction)
{
  double dx = a->xmax - a->xmin, dy = a->ymax - a->ymin;
  if (!(dx > 0)) {
    dx = fabs (a->xmin) > 0 ? fabs (a->xmin) * 0.1 : 1.0;
    a->xmin -= dx / 2;
    a->xmax += dx / 2;
  }
  if (!(dy > 0)) {
    dy = fabs (a->ymin) > 0 ? fabs (a->ymin) * 0.1 : 1.0;
    a->ymin -= dy / 2;
    a->ymax += dy / 2;
  }
  a->xmin -= fraction * dx;
  a->xmax += fraction * dx;
  a->ymin -= fraction * dy;
  a->ymax += fraction * dy;
}

void
th_plot_map (const ThPlotArea *a, double x, double y, int *px, int *py)
{
  *px = a->x0 + (int) lround ((x - a->xmin) / (a->xmax - a->xmin) * (a->x1 - a->x0));
  *py = a->y1 - (int) lround ((y - a->ymin) / (a->ymax - a->ymin) * (a->y1 - a->y0));
}

static void
format_tick (char *buf, gsize size, double v, double step)
{
  /* enough decimals for the step: 0.25 needs two */
  int decimals = 0;
  while (decimals < 6 && fabs (step * pow (10, decimals) - round (step * pow (10, decimals))) > 1e-6)
    decimals++;
  if (fabs (v) < step * 1e-9)
    v = 0.0;   /* no "-0.0" */
  g_snprintf (buf, size, "%.*f", decimals, v);
}

/* A round step (1, 2, 2.5 or 5 times a power of ten) giving three to five intervals
 * over RANGE, so that the tick labels are the values where the lines are. */
static double
nice_step (double range)
{
  double raw = range / 5, mag, f;
  if (!(raw > 0))
    return 1.0;
  mag = pow (10, floor (log10 (raw)));
  f = raw / mag;
  return (f <= 1 ? 1 : f <= 2 ? 2 : f <= 2.5 ? 2.5 : f <= 5 ? 5 : 10) * mag;
}

void
th_plot_axes (ThCanvas *c, const ThPlotArea *a, const char *xlabel, const char *ylabel,
              const char *title)
{
  static const guint8 black[3] = { 0, 0, 0 }, grey[3] = { 200, 200, 200 };
  char buf[32];
  double xs = nice_step (a->xmax - a->xmin), ys = nice_step (a->ymax - a->ymin);

  for (double fx = ceil (a->xmin / xs - 1e-9) * xs; fx <= a->xmax + xs * 1e-9; fx += xs) {
    int px, py;
    th_plot_map (a, fx, a->ymin, &px, &py);
    th_canvas_line (c, px, a->y0, px, a->y1, grey);
    format_tick (buf, sizeof buf, fx, xs);
    th_canvas_text (c, px - (int) th_canvas_text_width (buf, 1) / 2, a->y1 + 4, 1, buf, black);
  }
  for (double fy = ceil (a->ymin / ys - 1e-9) * ys; fy <= a->ymax + ys * 1e-9; fy += ys) {
    int px, py;
    th_plot_map (a, a->xmin, fy, &px, &py);
    th_canvas_line (c, a->x0, py, a->x1, py, grey);
    format_tick (buf, sizeof buf, fy, ys);
    th_canvas_text (c, a->x0 - 3 - (int) th_canvas_text_width (buf, 1), py - 2, 1, buf, black);
  }
  th_canvas_line (c, a->x0, a->y0, a->x1, a->y0, black);
  th_canvas_line (c, a->x0, a->y1, a->x1, a->y1, black);
  th_canvas_line (c, a->x0, a->y0, a->x0, a->y1, black);
  th_canvas_line (c, a->x1, a->y0, a->x1, a->y1, black);
  if (xlabel)
    th_canvas_text (c, (a->x0 + a->x1) / 2 - (int) th_canvas_text_width (xlabel, 1) / 2,
                    a->y1 + 12, 1, xlabel, black);
  if (ylabel) /* above the axis, left-aligned: the font has no vertical text */
    th_canvas_text (c, a->x0 - 2, a->y0 - 8, 1, ylabel, black);
  if (title)
    th_canvas_text (c, (a->x0 + a->x1) / 2 - (int) th_canvas_text_width (title, 2) / 2,
                    a->y0 - 22, 2, title, black);
}

void
th_plot_polyline (ThCanvas *c, const ThPlotArea *a, const double *x, const double *y, guint n,
                  const guint8 color[3])
{
  int px0 = 0, py0 = 0;
  for (guint i = 0; i < n; i++) {
    int px, py;
    th_plot_map (a, x[i], y[i], &px, &py);
    if (i > 0)
      th_canvas_line (c, px0, py0, px, py, color);
    px0 = px;
    py0 = py;
  }
}

void
th_plot_point (ThCanvas *c, const ThPlotArea *a, double x, double y, int r, const guint8 color[3])
{
  int px, py;
  th_plot_map (a, x, y, &px, &py);
  th_canvas_box (c, px - r, py - r, 2 * r + 1, 2 * r + 1, color);
}

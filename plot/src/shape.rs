//! Figs. 6-7: the undeformed ring and the linear and nonlinear stationary shapes under the load.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use ringtire::RingParams;
use ringtire::analysis::displaced_positions;
use ringtire::ring::frame::node_angle;

use crate::util::{self, Axes, LEGEND, Mark, closed, equal_ranges, fmt_num, num, record};
use crate::{DrawResult, FONT, Figure};

/// The stationary shapes of one load case, displacements magnified by `exaggeration`.
#[derive(Clone, Debug)]
pub struct ShapeFigure {
    pub params: RingParams,
    /// Stationary state of the geometrically linear solve (u, w, alpha per node).
    pub linear: Vec<f64>,
    /// Stationary state of the nonlinear solve.
    pub nonlinear: Vec<f64>,
    /// Factor on the displacements in the picture (the CSV has the true ones too).
    pub exaggeration: f64,
}

/// An axis label in metres, without a "-0.00".
fn metres(v: f64) -> String {
    let s = format!("{v:.2}");
    if s == "-0.00" { "0.00".into() } else { s }
}

impl ShapeFigure {
    pub const SIZE: (u32, u32) = (1100, 1000);
}

impl Figure for ShapeFigure {
    fn size(&self) -> (u32, u32) {
        Self::SIZE
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let r = self.params.R;
        let k = self.exaggeration;
        let area = util::heading(
            root,
            "Stationary shape of the loaded, rotating ring (Figs. 6-7)",
            &[
                util::params_label(&self.params),
                format!("displacements magnified ×{} in the picture (the CSV has the true ones)", fmt_num(k)),
            ],
        )?;
        let (body, side) = area.split_horizontally(area.dim_in_pixel().0 - 300);
        let undeformed = displaced_positions(r, &self.nonlinear, 0.0);
        let linear = displaced_positions(r, &self.linear, k);
        let nonlinear = displaced_positions(r, &self.nonlinear, k);
        let b = util::bounds([undeformed.as_slice(), &linear, &nonlinear]);
        let pad = 0.06 * r;
        let (margin, xl, yl) = (20u32, 55u32, 75u32);
        let (w, h) = body.dim_in_pixel();
        let (xr, yr) = equal_ranges(
            (b.0.0 - pad, b.0.1 + pad),
            (b.1.0 - pad, b.1.1 + pad),
            w.saturating_sub(2 * margin + yl),
            h.saturating_sub(2 * margin + xl),
        );
        let mut chart = ChartBuilder::on(&body)
            .margin(margin)
            .x_label_area_size(xl)
            .y_label_area_size(yl)
            .build_cartesian_2d(xr, yr)?;
        chart
            .configure_mesh()
            .x_desc("x, forward [m]")
            .y_desc("z, up [m]")
            .fonts()
            .x_label_formatter(&|v| metres(*v))
            .y_label_formatter(&|v| metres(*v))
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.08))
            .draw()?;
        let grey = RGBColor(120, 120, 120);
        let (blue, red) = (util::colour(0), util::colour(3));
        chart.draw_series(DashedLineSeries::new(closed(&undeformed), 8, 5, grey.stroke_width(2)))?;
        chart.draw_series(LineSeries::new(closed(&linear), blue.stroke_width(2)))?;
        chart.draw_series(LineSeries::new(closed(&nonlinear), red.stroke_width(2)))?;
        // The wheel centre and the loaded base node.
        chart.draw_series([Cross::new((0.0, 0.0), 8, BLACK.stroke_width(2))])?;
        chart.draw_series([Circle::new((linear[0][0], linear[0][1]), 5, blue.filled())])?;
        chart.draw_series([Circle::new((nonlinear[0][0], nonlinear[0][1]), 5, red.filled())])?;
        let up = |q: &[f64]| -q[0] * 1e3;
        util::legend_column(
            &side,
            &[
                (Mark::Header, "Shapes".into()),
                (Mark::Dashed(grey), "undeformed".into()),
                (Mark::Line(blue), format!("linear, ×{}", fmt_num(k))),
                (Mark::Line(red), format!("nonlinear, ×{}", fmt_num(k))),
                (Mark::Header, String::new()),
                (Mark::Header, "× wheel centre (fixed)".into()),
                (Mark::Header, "• base node, loaded by F".into()),
                (Mark::Header, String::new()),
                (Mark::Header, "Base moves up (true scale):".into()),
                (Mark::Header, format!("   linear     {:.3} mm", up(&self.linear))),
                (Mark::Header, format!("   nonlinear  {:.3} mm", up(&self.nonlinear))),
            ],
        )?;
        let note = TextStyle::from((FONT, LEGEND).into_font()).pos(Pos::new(HPos::Left, VPos::Top));
        body.draw_text(
            &format!("displacements ×{}", fmt_num(k)),
            &note,
            ((margin + yl + 12) as i32, (margin + 10) as i32),
        )?;
        Ok(())
    }

    fn csv(&self) -> String {
        let nodes = self.params.nodes;
        let r = self.params.R;
        let k = self.exaggeration;
        let undeformed = displaced_positions(r, &self.nonlinear, 0.0);
        let linear = displaced_positions(r, &self.linear, k);
        let nonlinear = displaced_positions(r, &self.nonlinear, k);
        let mut out = String::from(
            "node,theta_rad,u_linear_m,w_linear_m,alpha_linear_rad,u_nonlinear_m,w_nonlinear_m,alpha_nonlinear_rad,\
             exaggeration,x_undeformed_m,z_undeformed_m,x_linear_plot_m,z_linear_plot_m,x_nonlinear_plot_m,\
             z_nonlinear_plot_m\n",
        );
        for i in 0..nodes {
            let mut f = vec![i.to_string(), num(node_angle(i, nodes))];
            f.extend(self.linear[3 * i..3 * i + 3].iter().map(|&v| num(v)));
            f.extend(self.nonlinear[3 * i..3 * i + 3].iter().map(|&v| num(v)));
            f.push(num(k));
            for p in [undeformed[i], linear[i], nonlinear[i]] {
                f.push(num(p[0]));
                f.push(num(p[1]));
            }
            record(&mut out, &f);
        }
        out
    }
}

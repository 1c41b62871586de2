//! Figs. 8-9: the first mode shapes about the stationary state, for a free and a fixed base.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use ringtire::analysis::{displaced_positions, mode_positions};
use ringtire::ring::frame::node_angle;
use ringtire::{Base, Mode, RingParams};

use crate::util::{self, CAPTION, LEGEND, closed, equal_ranges, fmt_num, num, record};
use crate::{DrawResult, FONT, Figure};

/// The modes of one base condition.
#[derive(Clone, Debug)]
pub struct ModeGroup {
    pub base: Base,
    pub modes: Vec<Mode>,
}

/// Mode shapes, one panel each, in groups (free base, fixed base).
#[derive(Clone, Debug)]
pub struct ModeShapesFigure {
    pub params: RingParams,
    /// The stationary state the modes vibrate about (u, w, alpha per node).
    pub stationary: Vec<f64>,
    pub groups: Vec<ModeGroup>,
    /// Amplitude of the largest displacement of each mode in the picture, m.
    pub amplitude: f64,
}

/// Panels per row.
const COLUMNS: usize = 4;
const PANEL: u32 = 300;
const GROUP_HEADER: u32 = 40;

impl ModeShapesFigure {
    fn rows(&self, group: &ModeGroup) -> u32 {
        group.modes.len().div_ceil(COLUMNS).max(1) as u32
    }

    fn header_height() -> u32 {
        // As in util::heading with two subtitles.
        14 + util::TITLE + 8 + 2 * (util::SUBTITLE + 8) + 6
    }

    fn base_label(base: Base) -> &'static str {
        match base {
            Base::Free => "Free base: wheel centre fixed, base node free (Fig. 8)",
            Base::Fixed => "Fixed base: wheel centre and base node fixed (Fig. 9)",
        }
    }
}

impl Figure for ModeShapesFigure {
    fn size(&self) -> (u32, u32) {
        let body: u32 = self.groups.iter().map(|g| GROUP_HEADER + self.rows(g) * PANEL).sum();
        (COLUMNS as u32 * PANEL, Self::header_height() + body + 10)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        root.fill(&WHITE)?;
        let r = self.params.R;
        let mut area = util::heading(
            root,
            "Mode shapes about the stationary state",
            &[
                util::params_label(&self.params),
                format!(
                    "grey: stationary shape (true scale); blue: + mode, largest displacement {} mm (real part)",
                    fmt_num(self.amplitude * 1e3)
                ),
            ],
        )?;
        let stationary = displaced_positions(r, &self.stationary, 1.0);
        let grey = RGBColor(150, 150, 150);
        let blue = util::colour(0);
        let red = util::colour(3);
        for group in &self.groups {
            let rows = self.rows(group);
            let (block, rest) = area.split_vertically(GROUP_HEADER + rows * PANEL);
            area = rest;
            let (head, grid) = block.split_vertically(GROUP_HEADER);
            head.fill(&RGBColor(238, 238, 238))?;
            head.draw_text(
                Self::base_label(group.base),
                &TextStyle::from((FONT, CAPTION + 2).into_font()).pos(Pos::new(HPos::Left, VPos::Center)),
                (14, GROUP_HEADER as i32 / 2),
            )?;
            let panels = grid.split_evenly((rows as usize, COLUMNS));
            for (k, (mode, panel)) in group.modes.iter().zip(&panels).enumerate() {
                let (cap, body) = panel.split_vertically(CAPTION + 12);
                cap.draw_text(
                    &format!("mode {}: {:.2} Hz, n = {}", k + 1, mode.frequency_hz, mode.wave_number),
                    &TextStyle::from((FONT, CAPTION).into_font()).pos(Pos::new(HPos::Center, VPos::Center)),
                    (PANEL as i32 / 2, (CAPTION as i32 + 12) / 2),
                )?;
                let shape = mode_positions(r, &self.stationary, &mode.shape, self.amplitude);
                let b = util::bounds([stationary.as_slice(), &shape]);
                let pad = 0.04 * r;
                let (w, h) = body.dim_in_pixel();
                let (xr, yr) =
                    equal_ranges((b.0.0 - pad, b.0.1 + pad), (b.1.0 - pad, b.1.1 + pad), w - 16, h.saturating_sub(16));
                let mut chart = ChartBuilder::on(&body).margin(8).build_cartesian_2d(xr, yr)?;
                chart.draw_series(LineSeries::new(closed(&stationary), grey.stroke_width(1)))?;
                chart.draw_series(LineSeries::new(closed(&shape), blue.stroke_width(2)))?;
                chart.draw_series([Cross::new((0.0, 0.0), 5, BLACK.stroke_width(1))])?;
                let base = (shape[0][0], shape[0][1]);
                match group.base {
                    Base::Fixed => chart.draw_series([TriangleMarker::new(base, 7, red.filled())])?,
                    Base::Free => chart.draw_series([Circle::new(base, 4, red.filled())])?,
                };
            }
            if group.modes.is_empty() {
                grid.draw_text(
                    "no modes",
                    &TextStyle::from((FONT, LEGEND).into_font()).pos(Pos::new(HPos::Left, VPos::Top)),
                    (14, 14),
                )?;
            }
        }
        Ok(())
    }

    fn csv(&self) -> String {
        let nodes = self.params.nodes;
        let mut out = String::from(
            "base,mode,frequency_hz,wave_number,growth_rate_per_s,node,theta_rad,u_re,u_im,w_re,w_im,alpha_re,alpha_im,\
             x_plot_m,z_plot_m\n",
        );
        for group in &self.groups {
            let base = match group.base {
                Base::Free => "free",
                Base::Fixed => "fixed",
            };
            for (k, m) in group.modes.iter().enumerate() {
                let pos = mode_positions(self.params.R, &self.stationary, &m.shape, self.amplitude);
                for (i, p) in pos.iter().enumerate().take(nodes) {
                    let mut f = vec![
                        base.to_string(),
                        (k + 1).to_string(),
                        num(m.frequency_hz),
                        m.wave_number.to_string(),
                        num(m.growth_rate),
                        i.to_string(),
                        num(node_angle(i, nodes)),
                    ];
                    for c in &m.shape[3 * i..3 * i + 3] {
                        f.push(num(c.re));
                        f.push(num(c.im));
                    }
                    f.push(num(p[0]));
                    f.push(num(p[1]));
                    record(&mut out, &f);
                }
            }
        }
        out
    }
}

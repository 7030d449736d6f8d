//! Sound of the tip motion (off by default): the blade's 6-10 Hz motion is below hearing, so it
//! drives a tone instead: the loudness follows the tip's recent RMS relative to the
//! uncontrolled run's (loud without control, quiet when the controller works), the pitch
//! follows the signed tip displacement (a vibrato at the blade's own frequencies).
//!
//! The web plays it with WebAudio (an oscillator and a gain node, web-sys). Natively there is
//! no sound: an audio output crate (cpal/rodio) is heavy for this; left out.

use crate::model::Model;

/// Base pitch of the tone [Hz] (assumed: comfortable, audible on laptop speakers).
pub const BASE_HZ: f64 = 220.0;
/// Largest output gain (0..1) (assumed: quiet enough not to startle a class).
pub const MAX_GAIN: f64 = 0.25;
/// Window of the "recent" RMS that sets the loudness [s].
pub const RECENT_S: f64 = 0.2;

/// Whether the app can play sound on this target.
pub const AVAILABLE: bool = cfg!(target_arch = "wasm32");

/// Tone parameters: (gain 0..[`MAX_GAIN`], frequency [Hz]) for the main run now; None
/// without a run.
pub fn tone(model: &Model) -> Option<(f64, f64)> {
    let run = model.runs.first()?;
    // Reference: the uncontrolled twin's RMS over the last second (same disturbance).
    let second = run.recorder().recent(1.0);
    let reference = second.rms_uncontrolled_m.max(second.rms_controlled_m);
    if reference.is_nan() || reference <= 0.0 {
        return Some((0.0, BASE_HZ));
    }
    let level = (run.recorder().recent(RECENT_S).rms_controlled_m / reference).clamp(0.0, 1.0);
    let x = (run.last().tip_m / (2.0 * reference)).clamp(-1.0, 1.0);
    Some((MAX_GAIN * level, BASE_HZ * 2f64.powf(x)))
}

/// Plays the tone (None: silence). Web only; a no-op natively.
pub fn play(tone: Option<(f64, f64)>) {
    #[cfg(target_arch = "wasm32")]
    web::play(tone);
    #[cfg(not(target_arch = "wasm32"))]
    let _ = tone;
}

#[cfg(target_arch = "wasm32")]
mod web {
    use std::cell::RefCell;

    use web_sys::{AudioContext, GainNode, OscillatorNode, OscillatorType};

    struct Voice {
        ctx: AudioContext,
        osc: OscillatorNode,
        gain: GainNode,
    }

    thread_local! {
        static VOICE: RefCell<Option<Voice>> = const { RefCell::new(None) };
    }

    fn make() -> Option<Voice> {
        let ctx = AudioContext::new().ok()?;
        let osc = ctx.create_oscillator().ok()?;
        osc.set_type(OscillatorType::Triangle);
        let gain = ctx.create_gain().ok()?;
        gain.gain().set_value(0.0);
        osc.connect_with_audio_node(&gain).ok()?;
        gain.connect_with_audio_node(&ctx.destination()).ok()?;
        osc.start().ok()?;
        Some(Voice { ctx, osc, gain })
    }

    pub(super) fn play(tone: Option<(f64, f64)>) {
        VOICE.with(|v| {
            let mut v = v.borrow_mut();
            match tone {
                Some((g, f)) => {
                    if v.is_none() {
                        *v = make();
                    }
                    if let Some(voice) = v.as_ref() {
                        // Browsers start an AudioContext suspended until a user gesture; the
                        // click on the sound checkbox is one (sticky activation).
                        let _ = voice.ctx.resume();
                        let t = voice.ctx.current_time();
                        let _ = voice.gain.gain().set_target_at_time(g as f32, t, 0.02);
                        let _ = voice.osc.frequency().set_target_at_time(f as f32, t, 0.01);
                    }
                }
                None => {
                    if let Some(voice) = v.take() {
                        let _ = voice.osc.stop();
                        let _ = voice.ctx.close();
                    }
                }
            }
        });
    }
}

// hrisim viewer page: the live picture and state over the WebSocket /ws (falls back to
// /stream.mjpg and polling /api/state), plots of the current run (up to 60 s, with the history
// from /api/history for a late visitor), drags, camera moves, keys and commands, and
// teleoperation of the tool (keys, a gamepad) with the tool wrench shown over the picture.
// Commands carry the token of the page's address (?token=, else the server's cookie); without a
// valid one the page is view-only: it shows everything, its controls are disabled.
// This module starts the page; the parts are modules of their own (no build step): common.js,
// connection.js, status.js, plots.js, picture.js, controls.js and teleop.js.
import { $ } from './common.js';
import { connect, loadAccess } from './connection.js';
import { drawPlots } from './plots.js';
import { drawArrow, requestViewport } from './picture.js';
import './controls.js';
import './teleop.js';

window.addEventListener('resize', () => { drawPlots(); drawArrow(); requestViewport(); });
new ResizeObserver(() => requestViewport()).observe($('view-box'));

loadAccess();
connect();

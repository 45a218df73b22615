// SPDX-License-Identifier: LGPL-2.1-or-later
// The web Turing test's page: one clip at a time from /turing/next, the answer
// POSTed to /turing/answer (the server acknowledges it once it is on disk; a failed
// post is retried by answering again). The buttons open when the clip has played
// to its end: the viewer judges the whole clip, as in the paper.
'use strict';

const video = document.getElementById('clip');
const status = document.getElementById('status');
const progress = document.getElementById('progress');
const start = document.getElementById('start');
const buttons = [document.getElementById('real'), document.getElementById('synthetic')];
let current = null;

function setState(state, text, error) {
  document.body.dataset.state = state;
  status.textContent = text || '';
  status.classList.toggle('error', !!error);
}

function enable(on) {
  for (const b of buttons) b.disabled = !on;
}

async function next() {
  enable(false);
  let reply;
  try {
    const r = await fetch('/turing/next', { credentials: 'same-origin', cache: 'no-store' });
    if (!r.ok) throw new Error((await r.json()).error || r.statusText);
    reply = await r.json();
  } catch (e) {
    setState('error', 'The server cannot be reached (' + e.message + '). Reload the page to go on.', true);
    return;
  }
  progress.textContent = reply.answered + ' of ' + reply.total + ' answered';
  if (reply.done) {
    current = null;
    video.removeAttribute('src');
    video.dataset.clip = '';
    for (const b of buttons) b.hidden = true;
    setState('done', 'Thank you: that was the last video.');
    return;
  }
  current = reply.clip;
  video.dataset.clip = current;
  video.src = reply.url;
  setState('playing', 'Watch and listen…');
  try {
    await video.play();
  } catch (e) {
    setState('error', 'The video does not play here (' + e.message + ').', true);
  }
}

async function answer(which) {
  if (!current) return;
  enable(false);
  setState('sending', 'Saving your answer…');
  try {
    const r = await fetch('/turing/answer', {
      method: 'POST', credentials: 'same-origin', cache: 'no-store',
      headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify({ clip: current, answer: which }),
    });
    const reply = await r.json();
    if (!r.ok || !reply.stored) throw new Error(reply.error || r.statusText);
  } catch (e) {
    // not acknowledged: the answer may be lost, so the viewer answers again
    setState('answer', 'Your answer was not saved (' + e.message + '): please answer again.', true);
    enable(true);
    return;
  }
  next();
}

video.addEventListener('ended', () => {
  setState('answer', 'Real or synthetic?');
  enable(true);
});
video.addEventListener('error', () => {
  setState('error', 'This video cannot be played: ' + (video.error ? video.error.message : ''), true);
});
start.addEventListener('click', () => {
  start.hidden = true;
  for (const b of buttons) b.hidden = false;
  next();
});
buttons[0].addEventListener('click', () => answer('real'));
buttons[1].addEventListener('click', () => answer('synthetic'));
setState('ready', 'Press Start when you are ready (sound on).');

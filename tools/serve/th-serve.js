// SPDX-License-Identifier: LGPL-2.1-or-later
// th-serve's live page: WebSocket signalling (docs/th-serve.md) and one
// RTCPeerConnection that receives the talking head's video and audio.
'use strict';

const $ = (id) => document.getElementById(id);

// What the page knows, open to tests and to the embedding app (window.thServe).
const state = {
  ws: null,
  pc: null,
  connected: false,
  events: [],        // every message from the server, in order
  latencies: [],     // ms from "say" pressed to its first speaking frame on screen
  pending: [],       // says not yet seen speaking: { submitted, rtpTimestamp }
  frames: [],        // recent frames shown: { rtp, at } (the newest 100)
};
window.thServe = state;

function setStatus (text, error) {
  $('status').textContent = text;
  $('status').classList.toggle('error', !!error);
}

function send (message) {
  if (state.ws && state.ws.readyState === WebSocket.OPEN)
    state.ws.send(JSON.stringify(message));
}

function enable (on) {
  $('say').disabled = !on;
  $('stop').disabled = !on;
}

// RTP timestamps wrap at 2^32: A is at or after B when A - B is below 2^31.
function rtpAtOrAfter (a, b) {
  return ((a - b) >>> 0) < 0x80000000;
}

// The first frame at or after the speaking frame's timestamp ends a measurement.
function matchLatency () {
  for (const p of state.pending) {
    if (p.rtpTimestamp === undefined || p.done)
      continue;
    const f = state.frames.find((fr) => rtpAtOrAfter(fr.rtp, p.rtpTimestamp));
    if (f) {
      p.done = true;
      state.latencies.push(f.at - p.submitted);
    }
  }
  state.pending = state.pending.filter((p) => !p.done);
}

function watchFrames (video) {
  if (!('requestVideoFrameCallback' in HTMLVideoElement.prototype))
    return;
  const onFrame = (now, meta) => {
    if (meta.rtpTimestamp !== undefined) {
      state.frames.push({ rtp: meta.rtpTimestamp, at: performance.now() });
      if (state.frames.length > 100)
        state.frames.shift();
      matchLatency();
    }
    video.requestVideoFrameCallback(onFrame);
  };
  video.requestVideoFrameCallback(onFrame);
}

async function onOffer (sdp) {
  await state.pc.setRemoteDescription({ type: 'offer', sdp });
  const answer = await state.pc.createAnswer();
  await state.pc.setLocalDescription(answer);
  send({ type: 'answer', sdp: answer.sdp });
}

function newPeer (iceServers) {
  const pc = new RTCPeerConnection({ bundlePolicy: 'max-bundle', iceServers });
  pc.onicecandidate = (e) => {
    if (e.candidate)
      send({ type: 'ice', candidate: e.candidate.candidate, sdpMLineIndex: e.candidate.sdpMLineIndex });
  };
  pc.ontrack = (e) => {
    const video = $('head');
    if (video.srcObject !== e.streams[0]) {
      video.srcObject = e.streams[0];
      video.play().catch(() => { $('sound').hidden = false; });
    }
  };
  pc.onconnectionstatechange = () => {
    if (pc.connectionState === 'connected') {
      setStatus('Connected: type a sentence.');
      enable(true);
    } else if (pc.connectionState === 'failed') {
      setStatus('The connection failed (a firewall? the server needs --stun beyond the LAN).', true);
      enable(false);
    }
  };
  return pc;
}

function onMessage (event) {
  let m;
  try {
    m = JSON.parse(event.data);
  } catch (e) {
    return;
  }
  state.events.push(m);
  switch (m.type) {
    case 'hello':
      state.pc = newPeer(m.iceServers || []);
      break;
    case 'offer':
      onOffer(m.sdp).catch((e) => setStatus('Cannot answer the offer: ' + e, true));
      break;
    case 'ice':
      if (state.pc)
        state.pc.addIceCandidate({ candidate: m.candidate, sdpMLineIndex: m.sdpMLineIndex })
          .catch(() => {});
      break;
    case 'saying':
      setStatus('Saying: ' + m.text);
      break;
    case 'speaking': {
      const p = state.pending.find((q) => q.rtpTimestamp === undefined);
      if (p)
        p.rtpTimestamp = m.rtpTimestamp;
      matchLatency();
      break;
    }
    case 'done':
      setStatus(m.interrupted ? 'Stopped.' : 'Done: type another sentence.');
      break;
    case 'voice':
      setStatus('Voice: ' + m.voice);
      break;
    case 'busy':
      setStatus(m.message, true);
      break;
    case 'error':
      setStatus(m.message, true);
      break;
  }
}

function connect () {
  const ws = new WebSocket((location.protocol === 'https:' ? 'wss://' : 'ws://') + location.host + '/ws');
  state.ws = ws;
  state.events = [];
  ws.onmessage = onMessage;
  ws.onopen = () => {
    state.connected = true;
    $('connect').textContent = 'Leave';
    setStatus('Starting the talking head…');
  };
  ws.onclose = (e) => {
    state.connected = false;
    enable(false);
    if (state.pc)
      state.pc.close();
    state.pc = null;
    $('connect').textContent = 'Connect';
    if (!$('status').classList.contains('error'))
      setStatus(e.reason ? 'Disconnected: ' + e.reason : 'Disconnected.');
  };
}

function leave () {
  if (state.ws)
    state.ws.close(1000, 'left');
}

$('say-form').addEventListener('submit', (e) => {
  e.preventDefault();
  const text = $('text').value.trim();
  if (!text)
    return;
  state.pending.push({ submitted: performance.now() });
  send({ type: 'say', text });
  $('text').value = '';
});
$('text').addEventListener('keydown', (e) => {
  if (e.key === 'Enter' && !e.shiftKey) {
    e.preventDefault();
    $('say-form').requestSubmit();
  }
});
const stop = () => {
  state.pending = [];
  send({ type: 'stop' });
};
$('stop').addEventListener('click', stop);
// Escape interrupts from anywhere on the page, as the Stop button does
document.addEventListener('keydown', (e) => {
  if (e.key === 'Escape' && state.connected)
    stop();
});
$('connect').addEventListener('click', () => (state.connected ? leave() : connect()));
$('sound').addEventListener('click', () => {
  $('head').play();
  $('sound').hidden = true;
});
const sendVoice = () => send({
  type: 'voice', language: $('language').value, voice: $('voice').value,
  rate: parseInt($('rate').value, 10) || 0,
});
$('language').addEventListener('change', sendVoice);
$('voice').addEventListener('change', sendVoice);
$('rate').addEventListener('change', sendVoice);

watchFrames($('head'));
connect();

// HTTP helpers for the parkmind API (docs/web.md). Errors come back as ApiError with the
// server's one-line message (the CLI's message for bad input).

export class ApiError extends Error {
  constructor(status, body) {
    super(body && body.error ? body.error : `HTTP ${status}`);
    this.status = status;
    this.body = body || {};
  }
}

async function answer(response) {
  const type = response.headers.get("content-type") || "";
  if (!response.ok) {
    let body = null;
    try { body = type.includes("json") ? await response.json() : { error: await response.text() }; } catch { body = null; }
    throw new ApiError(response.status, body);
  }
  return response;
}

export async function getJSON(url) {
  return (await answer(await fetch(url))).json();
}

export async function getText(url) {
  return (await answer(await fetch(url))).text();
}

function post(url, body) {
  return fetch(url, { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
}

export async function postJSON(url, body) {
  return (await answer(await post(url, body))).json();
}

export async function postBlob(url, body) {
  return (await answer(await post(url, body))).blob();
}

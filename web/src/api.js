// The query protocol from the browser: one key per tab (sessionStorage), sent as
// Authorization: Bearer on every call and never in a URL or cookie. Every failure becomes
// an ApiError with a message for the page.
const KEY = 'divitor.key';

export class ApiError extends Error {
  constructor(status, code, message) {
    super(message);
    this.status = status;
    this.code = code;
  }
}

export const session = {
  key: () => sessionStorage.getItem(KEY),
  signIn: (key) => sessionStorage.setItem(KEY, key),
  signOut: () => sessionStorage.removeItem(KEY),
};

const escapeAttr = (s) => String(s).replace(/&/g, '&amp;').replace(/"/g, '&quot;').replace(/</g, '&lt;');

export function attrs(map) {
  return Object.entries(map)
    .filter(([, v]) => v !== undefined && v !== null && v !== '')
    .map(([k, v]) => ` ${k}="${escapeAttr(v)}"`)
    .join('');
}
export { escapeAttr };

async function failure(response) {
  let code = 'http-' + response.status, message = response.statusText || 'the server refused the request';
  const text = await response.text().catch(() => '');
  const doc = new DOMParser().parseFromString(text, 'application/xml');
  const error = doc.querySelector('error');
  if (error) {
    code = error.getAttribute('code') || code;
    message = error.getAttribute('message') || message;
  } else if (text.trim()) {
    message = text.trim().slice(0, 300);
  }
  if (response.status === 401) message = 'The key was refused: it is wrong or has been revoked.';
  return new ApiError(response.status, code, message);
}

async function call(path, init = {}) {
  const key = session.key();
  if (!key) throw new ApiError(401, 'unauthorized', 'Sign in with your clinic key.');
  const headers = new Headers(init.headers || {});
  headers.set('Authorization', 'Bearer ' + key);
  let response;
  try {
    response = await fetch(path, { ...init, headers, credentials: 'omit', cache: 'no-cache' });
  } catch (e) {
    throw new ApiError(0, 'network', 'The server cannot be reached: ' + e.message);
  }
  if (!response.ok) throw await failure(response);
  return response;
}

// One protocol request (the inner element's XML); the response document.
export async function request(innerXml) {
  const response = await call('/v1/xml', {
    method: 'POST',
    headers: { 'Content-Type': 'application/xml' },
    body: `<divitor-request version="1">${innerXml}</divitor-request>`,
  });
  const doc = new DOMParser().parseFromString(await response.text(), 'application/xml');
  if (doc.querySelector('parsererror')) throw new ApiError(500, 'internal', 'The server sent an unreadable answer.');
  return doc;
}

const filePath = (exam, name) =>
  `/v1/exams/${encodeURIComponent(exam)}/files/${name.split('/').map(encodeURIComponent).join('/')}`;

export async function fileBytes(exam, name) {
  return (await call(filePath(exam, name))).arrayBuffer();
}
export async function fileText(exam, name) {
  return (await call(filePath(exam, name))).text();
}
export async function fileBlob(exam, name) {
  return (await call(filePath(exam, name))).blob();
}
export async function zipBlob(exam) {
  return (await call(`/v1/exams/${encodeURIComponent(exam)}/zip`)).blob();
}

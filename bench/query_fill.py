#!/usr/bin/python3
"""Fills a live divitor-scp with exams through its own protocol, as the lab would:
one <register-receipt> per exam (keep-alive HTTP), spread over the clinics.
usage: query_fill.py URL LAB_KEY EXAMS CLINIC_PREFIX CLINICS"""
import http.client
import sys
import urllib.parse

url, lab_key, count, prefix, clinics = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4], int(sys.argv[5])
u = urllib.parse.urlparse(url)
conn = http.client.HTTPConnection(u.hostname, u.port)
headers = {"Authorization": "Bearer " + lab_key, "Content-Type": "application/xml"}
for i in range(count):
    clinic = "%s%02d" % (prefix, i % clinics)
    day = 1 + (i * 7) % 28
    month = 1 + (i // 28) % 12
    body = ('<divitor-request version="1"><register-receipt exam="E%05d" clinic="%s" patient-id="P%05d" '
            'patient-name="Patient^%05d" received-date="2026%02d%02d" notes="bench"/></divitor-request>'
            % (i, clinic, i, i, month, day))
    conn.request("POST", "/v1/xml", body, headers)
    r = conn.getresponse()
    r.read()
    if r.status != 200:
        sys.exit("fill: HTTP %d for exam %d" % (r.status, i))
conn.close()

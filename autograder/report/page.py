"""report.html: one standalone page per submission (images embedded, no external assets).

Everything the student wrote or printed is escaped: their output is hostile text.
"""
from html import escape

STYLE = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;margin:0;background:#f4f6f8;color:#1d2630}
header{background:#18324b;color:#fff;padding:24px 32px}
header h1{margin:0 0 4px;font-size:22px}header .sub{opacity:.8;font-size:14px}
.total{float:right;text-align:right}.total .big{font-size:34px;font-weight:700}
.bar{height:8px;background:#ffffff33;border-radius:4px;margin-top:6px;width:220px}
.bar span{display:block;height:8px;border-radius:4px;background:#7bd88f}
main{max-width:1000px;margin:24px auto;padding:0 16px}
.card{background:#fff;border-radius:10px;box-shadow:0 1px 3px #0002;margin:0 0 18px;padding:18px 22px;border-left:6px solid #bbb}
.card.full{border-left-color:#2e7d32}.card.partial{border-left-color:#f9a825}.card.zero{border-left-color:#c62828}
.card h2{font-size:17px;margin:0;display:flex;justify-content:space-between;gap:12px}
.pts{white-space:nowrap;font-variant-numeric:tabular-nums}
.tag{font-size:11px;font-weight:600;text-transform:uppercase;border-radius:4px;padding:2px 6px;margin-left:8px;background:#eceff1;color:#455a64}
.tag.hidden{background:#ede7f6;color:#4527a0}.tag.timeout,.tag.failed{background:#ffebee;color:#b71c1c}.tag.error{background:#fff3e0;color:#e65100}
.reason{margin:10px 0;font-size:15px}
table.metrics{border-collapse:collapse;font-size:13px;margin:8px 0}
table.metrics td{padding:3px 12px 3px 0;border-bottom:1px solid #eee}table.metrics td:first-child{color:#607d8b}
img{max-width:100%;height:auto;display:block;margin:10px 0;border:1px solid #e0e0e0;border-radius:6px}
details{margin-top:8px;font-size:13px}summary{cursor:pointer;color:#37474f}
pre{background:#263238;color:#eceff1;padding:10px;border-radius:6px;overflow:auto;max-height:320px;white-space:pre-wrap;word-break:break-all}
.meta{color:#78909c;font-size:12px;margin-top:8px}.notes{background:#fff8e1;padding:10px 16px;border-radius:8px;margin-bottom:18px}
"""


def _card(entry):
    fraction = entry["score"] / entry["points"] if entry["points"] else 0.0
    kind = "full" if fraction >= 1 - 1e-9 else "partial" if fraction > 0 else "zero"
    tags = ""
    if entry["hidden"]:
        tags += '<span class="tag hidden">hidden</span>'
    if entry["outcome"] != "ok":
        tags += f'<span class="tag {escape(entry["outcome"])}">{escape(entry["outcome"])}</span>'
    metrics = "".join(f"<tr><td>{escape(k)}</td><td>{escape(_fmt(v))}</td></tr>"
                      for k, v in entry.get("metrics", {}).items())
    parts = [f'<section class="card {kind}" id="{escape(entry["name"])}">',
             f'<h2><span>{escape(entry["title"])}{tags}</span>'
             f'<span class="pts">{entry["score"]:g} / {entry["points"]:g}</span></h2>',
             f'<p class="reason">{escape(entry["reason"])}</p>']
    if metrics:
        parts.append(f'<table class="metrics">{metrics}</table>')
    parts += [f'<img alt="{escape(entry["title"])}" src="{uri}">' for uri in entry.get("plots", [])]
    if entry.get("details"):
        parts.append(f"<details open><summary>Traceback (your code)</summary><pre>{escape(entry['details'])}</pre></details>")
    if entry.get("student_output"):
        parts.append(f"<details><summary>Your program's output</summary><pre>{escape(entry['student_output'])}</pre></details>")
    parts.append(f'<div class="meta">scenario {escape(entry["name"])} · seed {entry["seed"]} · {entry["seconds"]:.2f} s</div></section>')
    return "\n".join(parts)


def _fmt(value):
    if isinstance(value, float):
        return f"{value:.4g}"
    return str(value)


def render(result):
    fraction = result["score"] / result["max_score"] if result["max_score"] else 0.0
    notes = "".join(f"<li>{escape(n)}</li>" for n in result.get("notes", []))
    cards = "\n".join(_card(e) for e in result["scenarios"])
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width,initial-scale=1">
<title>{escape(result['lab'])}: {escape(result['name'])}</title><style>{STYLE}</style></head>
<body><header><div class="total"><div class="big">{result['score']:g} / {result['max_score']:g}</div>
<div class="bar"><span style="width:{100 * fraction:.1f}%"></span></div><div class="sub">status: {escape(result['status'])}</div></div>
<h1>{escape(result.get('title', result['lab']))}</h1><div class="sub">lab {escape(result['lab'])} · submission {escape(result['name'])} · graded in {result['execution_time']:.1f} s</div>
<div style="clear:both"></div></header>
<main>{f'<div class="notes"><b>Notes</b><ul>{notes}</ul></div>' if notes else ''}
{cards}
</main></body></html>
"""

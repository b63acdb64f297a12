"""``parkmind kb``: show, compare and match knowledge bases.

``FILE`` is a knowledge-base JSON file, ``shipped`` (the evolved base that ships with parkmind,
the default) or ``empty``. The commands only parse and print; the work is in
:mod:`parkmind.knowledge`.
"""

from __future__ import annotations

import json

import typer

kb_app = typer.Typer(help="Inspect parking-decision knowledge bases (show, diff, match).", no_args_is_help=True,
                     context_settings={"help_option_names": ["-h", "--help"]}, rich_markup_mode=None)
KB_HELP = "Knowledge base: a JSON file, `shipped` (default) or `empty`."


def _entry_lines(entry) -> list[str]:
    lines = [f"[{entry.id}] {entry.scene_description}"]
    lines.append("  when:      " + ("; ".join(p.describe() for p in entry.when) or "(always)"))
    for label, values in (("allowed", entry.allowed), ("forbidden", entry.forbidden)):
        for v in values:
            lines.append(f"  {label + ':':10s} {v}")
    if entry.family:
        lines.append(f"  family:    {', '.join(entry.family)} (hint)")
    p = entry.provenance
    if p is not None:
        lines.append(f"  from:      {p.trigger_scene} (dossier {p.dossier_id}, candidate {p.candidate}, {p.operation} "
                     f"by {p.reviser or '?'}), generation {p.generation}, {p.version}, {p.created_at}")
    return lines


@kb_app.command("show")
def show_command(
    kb: str = typer.Argument("shipped", metavar="[FILE]", help=KB_HELP),
    as_json: bool = typer.Option(False, "--json", help="Print the base as JSON."),
) -> None:
    """Every entry of a knowledge base: where it applies, what it allows and forbids, provenance."""
    from parkmind.knowledge.store import knowledge_to_dict, resolve_knowledge

    knowledge = resolve_knowledge(kb)
    if as_json:
        typer.echo(json.dumps(knowledge_to_dict(knowledge), indent=1))
        return
    typer.echo(f"{kb}: {knowledge.version}, {len(knowledge)} entr{'y' if len(knowledge) == 1 else 'ies'}")
    for entry in knowledge.entries:
        typer.echo("")
        for line in _entry_lines(entry):
            typer.echo(line)


@kb_app.command("diff")
def diff_command(
    old: str = typer.Argument(..., metavar="A", help=KB_HELP),
    new: str = typer.Argument(..., metavar="B", help=KB_HELP),
    as_json: bool = typer.Option(False, "--json", help="Print the difference as JSON."),
) -> None:
    """Entries added, removed and changed from A to B (exit 0 equal, 1 different)."""
    from parkmind.knowledge.delta import diff_bases
    from parkmind.knowledge.store import resolve_knowledge

    a, b = resolve_knowledge(old), resolve_knowledge(new)
    d = diff_bases(a, b)
    if as_json:
        typer.echo(json.dumps(d, indent=1))
    else:
        typer.echo(f"{old} ({d['old_version']}) -> {new} ({d['new_version']})")
        for entry_id in d["added"]:
            typer.echo(f"+ {entry_id}")
            for line in _entry_lines(b.entry(entry_id))[1:]:
                typer.echo(f"+ {line}")
        for entry_id in d["removed"]:
            typer.echo(f"- {entry_id}")
        for entry_id, fields in d["changed"].items():
            typer.echo(f"~ {entry_id}")
            for name, (before, after) in fields.items():
                typer.echo(f"~   {name}: {json.dumps(before)} -> {json.dumps(after)}")
        if not (d["added"] or d["removed"] or d["changed"]):
            typer.echo("no difference")
    raise typer.Exit(0 if a.version == b.version else 1)


@kb_app.command("match")
def match_command(
    scene: str = typer.Argument(..., metavar="SCENE", help="Built-in name, scene .json or TPCAP .csv."),
    kb: str = typer.Option("shipped", "--kb", help=KB_HELP),
    limit: int = typer.Option(8, "--limit", min=1, help="Entries a decider receives at most."),
    as_json: bool = typer.Option(False, "--json", help="Print the scores as JSON."),
) -> None:
    """Which entries apply to SCENE and why: every entry scored, the ones a decider receives marked."""
    from parkmind.io import load_scene
    from parkmind.knowledge.retrieval import match
    from parkmind.knowledge.store import resolve_knowledge

    sc = load_scene(scene)
    knowledge = resolve_knowledge(kb)
    ranked = match(knowledge, sc)
    top = [r.id for r in ranked if r.applies][:limit]
    if as_json:
        typer.echo(json.dumps({"scene": sc.name, "knowledge_version": knowledge.version, "received": top,
                               "entries": [r.to_dict() for r in ranked]}, indent=1))
        return
    typer.echo(f"{sc.name} against {kb} ({knowledge.version}, {len(knowledge)} entries): "
               f"{len(top)} entr{'y' if len(top) == 1 else 'ies'} applied")
    for r in ranked:
        mark = "APPLIES" if r.id in top else ("applies (beyond --limit)" if r.applies else "no")
        typer.echo(f"[{r.id}] {mark}: score {r.score:.2f}, text similarity {r.similarity:.2f}"
                   f"{', family hint' if r.family_hint else ''}")
        for text in r.matched:
            typer.echo(f"    matched  {text}")
        for text in r.failed:
            typer.echo(f"    failed   {text}")

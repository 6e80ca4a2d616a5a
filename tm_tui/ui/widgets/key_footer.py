"""The footer of keys: the keys that fit, whole; never half a word ("v vie"). F1 lists the rest."""

from __future__ import annotations

from textual.widget import Widget
from textual.widgets import Footer
from textual.widgets._footer import FooterKey


class KeyFooter(Footer):
    """Textual's footer, but a key that does not fit in full is left out, with every key
    after it (the keys stay in their order of importance), so the palette hint never gets
    overwritten and no description is cut short."""

    async def recompose(self) -> None:
        await super().recompose()
        self.call_after_refresh(self._fit)

    def on_resize(self) -> None:
        self._fit()

    def _fit(self) -> None:
        if not self.is_attached or not self.size.width:
            return
        # keys, groups of keys and their labels, in order; the palette hint docks right
        parts = list(self.children)
        palette = [p for p in parts if isinstance(p, FooterKey) and p.has_class("-command-palette")]
        room = self.size.width - sum(self._width(p) + p.styles.margin.width for p in palette)
        edge = any(p.styles.border_left[0] not in ("", "none", "hidden") for p in palette)
        x = 0
        gap = 0  # the right margin of the part before (neighbouring margins overlap)
        fits = True
        for part in parts:
            if part in palette:
                continue
            margin = part.styles.margin
            end = x + max(gap, margin.left) + self._width(part)
            # a key's text ends in a blank (its description's padding), which may sit under
            # the palette hint's left edge when it has one: the words stay whole
            blank = 1 if edge and isinstance(part, FooterKey) and part.description else 0
            fits = fits and end - blank <= room
            part.display = fits
            if fits:
                x, gap = end, margin.right

    def _width(self, part: Widget) -> int:
        """Columns a part takes, measured from its content even while it is hidden."""
        return part.get_content_width(self.size, self.app.size) + part.styles.gutter.width

{%- for s in m.signal_indices %}
/// Index of `{{ s.label }}` (`[signals]` of law.toml).
pub const {{ s.constant }}: usize = {{ s.index }};
{%- endfor %}
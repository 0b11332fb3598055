# SPDX-License-Identifier: GPL-3.0-or-later
"""The interface in Portuguese (Brazil), the paper's language: Blender translates the labels,
tooltips' names, panel and operator titles and reports through ``bpy.app.translations``
once the language is set in Preferences > Interface > Translation."""

import bpy

_LABELS = {
    # Panels and their buttons
    "Bake": "Assar", "Bake All": "Assar tudo", "Bake Presets": "Predefinições de assado",
    "Lights and Shadows": "Luzes e sombras", "World": "Mundo", "Output": "Saída", "Method": "Método",
    "Compare": "Comparar", "View": "Ver", "Lambert Bake": "Lambert Bake",
    "{count} mesh(es) selected": "{count} malha(s) selecionada(s)",
    "Options: 3D Viewport > Sidebar > Lambert Bake": "Opções: Viewport 3D > Barra lateral > Lambert Bake",
    "The paper's methods:": "Os métodos do artigo:", "Solo:": "Sozinho:", "Solo: run Compare first":
        "Sozinho: rode Comparar antes", "Open Output Folder": "Abrir pasta de saída",
    "Live Relighting": "Reiluminação ao vivo", "Stop Live Relighting": "Parar a reiluminação ao vivo",
    "Byte colors are sRGB and clamped to 0..1": "Cores em byte são sRGB e limitadas a 0..1",
    # The bake options (engine/options.py)
    "Bake Type": "Tipo de assado", "Table Size": "Tamanho da tabela", "Rounding": "Arredondamento",
    "Domain": "Domínio", "Color Type": "Tipo de cor", "Attribute": "Atributo", "Blend": "Mistura",
    "Channel": "Canal", "Normalize": "Normalizar", "Topology Modifiers": "Modificadores de topologia",
    "Intensity": "Intensidade", "Ambient": "Ambiente", "Shadows": "Sombras", "Shadow Samples": "Amostras de sombra",
    "World Samples": "Amostras do mundo", "AO Distance": "Distância da OA", "Threads": "Threads",
    "Overwrite": "Sobrescrever",
    # Their choices (R, G, B, A and RGB stay as they are)
    "Lighting": "Iluminação", "Ambient Occlusion": "Oclusão ambiente", "Vertex": "Vértice",
    "Face Corner": "Canto de face", "Float": "Float", "Byte": "Byte", "Replace": "Substituir",
    "Multiply": "Multiplicar", "Add": "Somar", "Bake Before Them": "Assar antes deles", "Refuse": "Recusar",
    "Truncate": "Truncar", "Nearest": "Mais próximo", "Reference": "Referência",
    "Square-Root Table": "Tabela de raízes quadradas", "Integrated Normalization": "Normalização integrada",
    "Fast Inverse Square Root": "Raiz quadrada inversa rápida",
    "R": "R", "G": "G", "B": "B", "A": "A", "RGB": "RGB",
}
_OPERATORS = {
    "Bake Lambert Lighting": "Assar iluminação de Lambert",
    "Bake Lambert Lighting (All Meshes)": "Assar iluminação de Lambert (todas as malhas)",
    "Compare Methods": "Comparar métodos", "Add Method": "Adicionar método", "Remove Method": "Remover método",
    "Move Method Up": "Subir método", "Move Method Down": "Descer método",
    "Add Bake Preset": "Adicionar predefinição",
    "Side by Side": "Lado a lado", "Remove Side by Side": "Remover lado a lado", "Solo": "Sozinho",
    "Live Relighting": "Reiluminação ao vivo",
}
_REPORTS = {"Cancelled: nothing was changed": "Cancelado: nada foi alterado", "Esc to cancel": "Esc para cancelar"}

TRANSLATIONS = {"pt_BR": {**{("*", text): pt for text, pt in {**_LABELS, **_REPORTS}.items()},
                          **{("Operator", text): pt for text, pt in _OPERATORS.items()}}}


def register():
    unregister()   # registering twice must not fail
    bpy.app.translations.register(__package__, TRANSLATIONS)


def unregister():
    try:
        bpy.app.translations.unregister(__package__)
    except (ValueError, RuntimeError):
        pass   # not registered
